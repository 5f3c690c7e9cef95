// Lección: Shadow mapping. Pass 1 draws the scene from the light into a depth
// texture (an FBO with no colour); pass 2 draws it from the camera and asks that
// texture, with textureProj on a sampler2DShadow, whether each fragment is the
// nearest thing the light sees. Every problem of the lecture is a parameter.
import { mat3, mat4, vec3 } from "gl-matrix";
import { createFramebuffer, deleteFramebuffer, withTarget } from "../core/framebuffer.js";
import { createMesh, deleteMesh, drawSolid, exampleCube, examplePlane, exampleSphere, POSITION_LOCATION } from "../core/geometry.js";
import { loadPhong } from "../core/phong.js";
import { allPrograms, loadProgram } from "../core/program.js";
import { BIAS_MATRIX } from "../core/matrices.js";
import { BACKGROUND, matte, placed } from "../core/scene.js";
import { objectInfo } from "../core/sceneInfo.js";

const LIGHT_COLOURS = {
  ambient: [0.25, 0.25, 0.25],
  diffuse: [0.85, 0.85, 0.85],
  specular: [0.9, 0.9, 0.9],
};

// Every object lies inside this sphere; the light's frustum is fitted around it,
// so the whole scene is in the map and no texel is wasted far outside it.
export const SCENE_CENTRE = [0, 0.5, 0];
export const SCENE_RADIUS = 4.3;

const MARKER_COLOUR = [1.0, 0.9, 0.35];
const FRUSTUM_COLOUR = [1.0, 0.8, 0.3];
const MARKER_SCALE = 0.16; // the marker is a sphere of radius 0.08

// Boxes and a ball resting on the floor (their contact shadows show peter-panning
// first) and a one-sided board facing the light: an open surface, which
// disappears from the map when the depth pass culls front faces.
function buildScene(cube, plane, ball) {
  return [
    { name: "floor", mesh: plane, model: placed([0, 0, 0], [6, 1, 6]),
      material: { ...matte(0.85, 0.85, 0.8), checkerTint: [0.3, 0.3, 0.32], checkerSize: 1 } },
    { name: "column", mesh: cube, model: placed([-1.6, 1.0, -1.0], [0.7, 2.0, 0.7]), material: matte(0.95, 0.55, 0.15) },
    { name: "block", mesh: cube, model: placed([1.1, 0.35, -1.5], [1.4, 0.7, 0.8], { yawDegrees: 15 }), material: matte(0.9, 0.9, 0.9) },
    { name: "ball", mesh: ball, model: placed([-0.4, 0.5, 0.8], [1, 1, 1]), material: matte(0.85, 0.25, 0.2, 0.6, 32) },
    { name: "board", mesh: plane, model: placed([1.5, 0.5, 0.5], [1.0, 1, 1.0], { yawDegrees: -30, pitchDegrees: 90 }), material: matte(0.3, 0.5, 0.9) },
  ];
}

export async function init(gl) {
  const [plain, lit, depth, flat, mapView] = await allPrograms(gl, [
    loadPhong(gl),
    loadPhong(gl, "/static/shaders/shadow-lit.vert", "/static/shaders/shadow-lit.frag"),
    loadProgram(gl, "/static/shaders/shadow-position.vert", "/static/shaders/shadow-depth.frag"),
    loadProgram(gl, "/static/shaders/shadow-position.vert", "/static/shaders/flat-colour.frag"),
    loadProgram(gl, "/static/shaders/fullscreen.vert", "/static/shaders/shadow-map-view.frag"),
  ]);
  const cube = createMesh(gl, exampleCube);
  const plane = createMesh(gl, examplePlane);
  const sphere = createMesh(gl, exampleSphere);
  const objects = buildScene(cube, plane, sphere);
  return {
    plain, lit, depth, flat, mapView, objects, sphere, meshes: [cube, plane, sphere],
    shadow: createShadowMap(gl), frustum: createFrustumLines(gl),
  };
}

// Frees what init made (demo.reload() calls it on the state it replaces).
export function dispose(gl, { plain, lit, depth, flat, mapView, meshes, shadow, frustum }) {
  [plain, lit, depth, flat, mapView].forEach(({ program }) => gl.deleteProgram(program));
  meshes.forEach((mesh) => deleteMesh(gl, mesh));
  deleteFramebuffer(gl, shadow);
  gl.deleteSampler(shadow.viewSampler);
  gl.deleteVertexArray(frustum.vao);
  gl.deleteBuffer(frustum.buffer);
}

// #region lightCamera
// The light as a camera looking at the scene's centre. Spot: a perspective
// projection whose field of view just holds the scene's bounding sphere.
// Directional: an orthographic box around that sphere (parallel rays, the
// direction from the position to the centre).
export function lightCamera(params) {
  const position = [params.lightX, params.lightY, params.lightZ];
  const distance = vec3.distance(position, SCENE_CENTRE);
  const overhead = Math.hypot(position[0] - SCENE_CENTRE[0], position[2] - SCENE_CENTRE[2]) < 1e-3;
  const view = mat4.lookAt(mat4.create(), position, SCENE_CENTRE, overhead ? [0, 0, -1] : [0, 1, 0]);
  const far = distance + SCENE_RADIUS;
  const projection = mat4.create();
  let near;
  if (params.light === "spot") {
    near = Math.max(distance - SCENE_RADIUS, 0.05); // a light inside the sphere cannot see all of it
    const fov = 2 * Math.asin(Math.min(SCENE_RADIUS / distance, 0.97));
    mat4.perspective(projection, fov, 1, near, far);
  } else {
    near = distance - SCENE_RADIUS;
    mat4.ortho(projection, -SCENE_RADIUS, SCENE_RADIUS, -SCENE_RADIUS, SCENE_RADIUS, near, far);
  }
  const viewProjection = mat4.multiply(mat4.create(), projection, view);
  // World → shadow-map texture space: s = B · P_light · V_light · world.
  const shadowMapMatrix = mat4.multiply(mat4.create(), BIAS_MATRIX, viewProjection);
  const towardsLight = vec3.normalize(vec3.create(), vec3.subtract(vec3.create(), position, SCENE_CENTRE));
  return { position, view, projection, viewProjection, shadowMapMatrix, near, far, towardsLight };
}
// #endregion

// #region shadowMap
// The shadow map: a depth texture as the only attachment of a framebuffer object (no
// colour is written or read: drawBuffers([NONE])). sampler2DShadow: textureProj
// compares the reference depth with the stored one (1 where reference <= stored:
// the light reaches the fragment).
function createShadowMap(gl) {
  const shadow = createFramebuffer(gl, { colors: [], depth: { format: "DEPTH_COMPONENT24", compare: "LEQUAL" } });
  shadow.filter = "nearest"; // how it is read (createFramebuffer's NEAREST), until prepareShadowMap changes it
  // Looking at the map as an image needs it without comparison: a sampler object
  // overrides the texture's own compare mode while the view samples it.
  shadow.viewSampler = gl.createSampler();
  gl.samplerParameteri(shadow.viewSampler, gl.TEXTURE_COMPARE_MODE, gl.NONE);
  gl.samplerParameteri(shadow.viewSampler, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
  gl.samplerParameteri(shadow.viewSampler, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
  gl.samplerParameteri(shadow.viewSampler, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
  gl.samplerParameteri(shadow.viewSampler, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
  return shadow;
}

// A new mapSize allocates the texture again; a new filter only changes how it is read.
function prepareShadowMap(gl, shadow, size, filter) {
  shadow.resize(size, size);
  if (filter !== shadow.filter) {
    // LINEAR on a depth texture in compare mode blends the answers of the 2×2
    // nearest texels: the hardware's own small PCF.
    const mode = filter === "linear" ? gl.LINEAR : gl.NEAREST;
    gl.bindTexture(gl.TEXTURE_2D, shadow.depth);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, mode);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, mode);
    gl.bindTexture(gl.TEXTURE_2D, null);
    shadow.filter = filter;
  }
}
// #endregion

// #region drawScene
export function draw(gl, state, frame) {
  const { params } = frame;
  const light = lightCamera(params);
  prepareShadowMap(gl, state.shadow, params.mapSize, params.filter);

  // Pass 1: the scene from the light, depth only, into the whole shadow map.
  withTarget(gl, state.shadow, frame, () => {
    gl.clear(gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    drawDepthPass(gl, state, light, params);
  });

  // Pass 2: the scene from the camera, into where demo.js wants the final image
  // (the canvas, or a buffer view's FBO), bound again by withTarget.
  gl.clearColor(...BACKGROUND, 1.0);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);

  if (params.view === "shadow-map") {
    showShadowMap(gl, state, light, mapViewport(frame.viewport));
  } else if (params.view === "light") {
    const square = mapViewport(frame.viewport);
    gl.viewport(...square);
    drawCameraPass(gl, state, { view: light.view, projection: light.projection }, light, params);
  } else {
    drawCameraPass(gl, state, frame, light, params);
    drawLightMarker(gl, state, frame, light);
    if (params.frustum === "on") drawFrustum(gl, state, frame, light);
    if (params.inset === "on") showShadowMap(gl, state, light, insetViewport(frame.viewport));
  }
}
// #endregion

// #region depthPass
function drawDepthPass(gl, { depth, objects }, light, params) {
  gl.useProgram(depth.program);
  if (params.cullFrontInDepthPass === "on") {
    gl.enable(gl.CULL_FACE);
    gl.cullFace(gl.FRONT); // only the faces turned away from the light reach the map
  }
  const clip = mat4.create();
  for (const object of objects) {
    gl.uniformMatrix4fv(depth.uniforms.clipMatrix, false, mat4.multiply(clip, light.viewProjection, object.model));
    drawSolid(object.mesh);
  }
  gl.disable(gl.CULL_FACE);
}
// #endregion

// #region cameraPass
function drawCameraPass(gl, { lit, shadow, objects }, camera, light, params) {
  lit.use(camera, { ...LIGHT_COLOURS, position: light.position });
  const u = lit.uniforms;
  gl.activeTexture(gl.TEXTURE1);
  gl.bindTexture(gl.TEXTURE_2D, shadow.depth);
  gl.uniform1i(u.shadowMap, 1);
  gl.uniformMatrix4fv(u.shadowMapMatrix, false, light.shadowMapMatrix);
  gl.uniform1f(u.texel, 1 / shadow.width);
  gl.uniform1i(u.pcfRadius, (Number(params.pcf) - 1) / 2);
  gl.uniform1f(u.bias, params.bias);
  gl.uniform1f(u.slopeBias, params.slopeBias);
  gl.uniform1i(u.directional, params.light === "directional" ? 1 : 0);
  // The view's rotation takes the light's direction to eye space, where Phong works.
  gl.uniform3fv(u.towardsLight, vec3.transformMat3(vec3.create(), light.towardsLight, mat3.fromMat4(mat3.create(), camera.view)));
  for (const object of objects) {
    lit.setObject(object.model, object.material);
    drawSolid(object.mesh);
  }
  gl.bindTexture(gl.TEXTURE_2D, null);
  gl.activeTexture(gl.TEXTURE0);
}
// #endregion

// #region showShadowMap
// The depth texture as an image, in `viewport`. Depth test off: it is a picture
// over whatever is there.
function showShadowMap(gl, { mapView, shadow }, light, viewport) {
  gl.viewport(...viewport);
  gl.scissor(...viewport);
  gl.disable(gl.DEPTH_TEST);
  gl.useProgram(mapView.program);
  gl.activeTexture(gl.TEXTURE1);
  gl.bindTexture(gl.TEXTURE_2D, shadow.depth);
  gl.bindSampler(1, shadow.viewSampler); // compare mode NONE: read the stored depth itself
  gl.uniform1i(mapView.uniforms.depthMap, 1);
  gl.uniform4fv(mapView.uniforms.viewport, viewport);
  gl.uniform1f(mapView.uniforms.near, light.near);
  gl.uniform1f(mapView.uniforms.far, light.far);
  gl.uniform1i(mapView.uniforms.perspective, light.projection[11] !== 0 ? 1 : 0);
  gl.drawArrays(gl.TRIANGLES, 0, 3);
  gl.bindSampler(1, null);
  gl.bindTexture(gl.TEXTURE_2D, null);
  gl.activeTexture(gl.TEXTURE0);
  gl.enable(gl.DEPTH_TEST);
}
// #endregion

// The largest square centred in the view: the light's projection is square.
export function mapViewport([x, y, width, height]) {
  const side = Math.min(width, height);
  return [x + Math.floor((width - side) / 2), y + Math.floor((height - side) / 2), side, side];
}

// A small square in the top right corner of the scene view.
export function insetViewport([x, y, width, height]) {
  const side = Math.max(16, Math.round(0.3 * Math.min(width, height)));
  const gap = 4;
  return [x + width - side - gap, y + height - side - gap, side, side];
}

function markerModel(light) {
  return placed(light.position, [MARKER_SCALE, MARKER_SCALE, MARKER_SCALE]);
}

// Unlit, and not in the depth pass: the marker shows where the light is and casts nothing.
function drawLightMarker(gl, { flat, sphere }, frame, light) {
  const clip = mat4.multiply(mat4.create(), frame.projection, frame.view);
  gl.useProgram(flat.program);
  gl.uniformMatrix4fv(flat.uniforms.clipMatrix, false, mat4.multiply(clip, clip, markerModel(light)));
  gl.uniform4fv(flat.uniforms.colour, [...MARKER_COLOUR, 1]);
  drawSolid(sphere);
}

// The 12 edges of the NDC cube; the light's inverse view-projection takes them to
// world space, so the lines are the light's frustum for any light.
function createFrustumLines(gl) {
  const corners = [];
  for (let i = 0; i < 8; i++) corners.push([i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1]);
  const edges = [];
  for (let a = 0; a < 8; a++) {
    for (const bit of [1, 2, 4]) if (!(a & bit)) edges.push(...corners[a], ...corners[a | bit]);
  }
  const vao = gl.createVertexArray();
  gl.bindVertexArray(vao);
  const buffer = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
  gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(edges), gl.STATIC_DRAW);
  gl.enableVertexAttribArray(POSITION_LOCATION);
  gl.vertexAttribPointer(POSITION_LOCATION, 3, gl.FLOAT, false, 0, 0);
  gl.bindVertexArray(null);
  return { vao, buffer, count: edges.length / 3 };
}

function drawFrustum(gl, { flat, frustum }, frame, light) {
  const clip = mat4.multiply(mat4.create(), frame.projection, frame.view);
  mat4.multiply(clip, clip, mat4.invert(mat4.create(), light.viewProjection));
  gl.useProgram(flat.program);
  gl.uniformMatrix4fv(flat.uniforms.clipMatrix, false, clip);
  gl.uniform4fv(flat.uniforms.colour, [...FRUSTUM_COLOUR, 1]);
  gl.bindVertexArray(frustum.vao);
  gl.drawArrays(gl.LINES, 0, frustum.count);
  gl.bindVertexArray(null);
}

// One plain pass of the same scene: the course's Phong once, no shadow map.
export function drawPlain(gl, { plain, objects }, frame) {
  gl.clearColor(...BACKGROUND, 1.0);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
  gl.enable(gl.DEPTH_TEST);
  plain.use(frame, { ...LIGHT_COLOURS, position: [frame.params.lightX, frame.params.lightY, frame.params.lightZ] });
  for (const object of objects) {
    plain.setObject(object.model, object.material);
    drawSolid(object.mesh);
  }
}

export function info(state, frame) {
  const { params } = frame;
  const light = lightCamera(params);
  const directional = params.light === "directional";
  return {
    light: {
      ...LIGHT_COLOURS,
      type: params.light,
      position: light.position,
      target: SCENE_CENTRE,
      ...(directional && { direction: Array.from(light.towardsLight) }), // oracle.phong: a light from one direction
      view: Array.from(light.view),
      projection: Array.from(light.projection),
      shadowMapMatrix: Array.from(light.shadowMapMatrix),
      near: light.near,
      far: light.far,
      sceneRadius: SCENE_RADIUS, // the frustum is fitted to the sphere around target of this radius
    },
    mapSize: state.shadow.width || params.mapSize,
    biasMatrix: BIAS_MATRIX,
    background: BACKGROUND,
    objects: state.objects.map((object) => objectInfo(object)),
    marker: { shape: "sphere", model: Array.from(markerModel(light)), colour: MARKER_COLOUR },
    mapViewport: params.view === "scene" ? null : mapViewport(frame.viewport),
    inset: params.view === "scene" && params.inset === "on" ? insetViewport(frame.viewport) : null,
  };
}

export function formulaValues(params) {
  const n = Number(params.pcf);
  return {
    bias: params.bias.toFixed(4),
    slopeBias: params.slopeBias.toFixed(4),
    n: String(n),
    lookups: String(n * n),
    texel: (1 / params.mapSize).toPrecision(3),
  };
}

// Where bias stops hiding acne and where it starts detaching shadows, for the
// diagram's red marks (the lesson's text explains both).
const ACNE_BELOW = 0.001;
const PETER_PANNING_ABOVE = 0.01;
const BLOCKY_BELOW = 512;

export function pipeline(params, t) {
  const n = params.pcf;
  return {
    "shadow-pass": {
      lines: [`${params.mapSize}² DEPTH_COMPONENT24`, "drawBuffers([NONE])"],
      wrong: params.mapSize < BLOCKY_BELOW,
    },
    culling: params.cullFrontInDepthPass === "on"
      ? { lines: [t("diagram.shadow.depth-pass"), "cullFace(FRONT)"], wrong: true }
      : { lines: [t("diagram.shadow.depth-pass"), "disable(CULL_FACE)"], wrong: false },
    vertex: { lines: ["shadowCoord =", "B · P_L · V_L · M · v"], wrong: false },
    fragment: {
      lines: [`bias ${params.bias} + ${params.slopeBias}·tan θ`, `PCF ${n}×${n}`],
      // Without the slope term the steep faces (the column's) keep their acne.
      wrong: params.bias < ACNE_BELOW || params.bias > PETER_PANNING_ABOVE || params.slopeBias === 0,
    },
    sampler: {
      lines: ["sampler2DShadow, LEQUAL", params.filter === "linear" ? "LINEAR (2×2)" : "NEAREST"],
      wrong: false,
    },
    framebuffer: { lines: [t("diagram.shadow.pass1"), t("diagram.shadow.pass2")], wrong: false },
  };
}
