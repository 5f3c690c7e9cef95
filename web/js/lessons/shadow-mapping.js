// Lección: Shadow mapping. Pass 1 draws the scene from the light into a depth
// texture (an FBO with no colour); pass 2 draws it from the camera and asks that
// texture, with textureProj on a sampler2DShadow, whether each fragment is the
// nearest thing the light sees. Every problem of the lecture is a parameter. Beyond
// the lecture, softness = pcss | vsm give the shadow of a square light of side
// lightSize, and view = ground-truth | error compare the visibility with the one the
// server ray-traces for that light (server/references/area_light.py) from the same scene file,
// web/scenes/shadow-mapping.json.
import { mat3, mat4, vec3 } from "gl-matrix";
import { DemoError } from "../core/errors.js";
import { createFramebuffer, deleteFramebuffer, withTarget } from "../core/framebuffer.js";
import { createMesh, deleteMesh, drawSolid, exampleCube, examplePlane, exampleSphere, POSITION_LOCATION } from "../core/geometry.js";
import { loadPhong, loadPhongOnDemand } from "../core/phong.js";
import { allPrograms, fetchText, loadProgram, loadProgramOnDemand } from "../core/program.js";
import { BIAS_MATRIX } from "../core/matrices.js";
import { createReference, deleteReference, referenceInfo, referenceStatus, referenceUrl, requestReference } from "../core/reference.js";
import { compareWithReference } from "../core/referenceStatistics.js";
import { createNoiseTexture, random, rotationAngles } from "../core/rotationNoise.js";
import { placed, placement } from "../core/scene.js";
import { objectInfo } from "../core/sceneInfo.js";

// Boxes and a ball resting on the floor (their contact shadows show peter-panning
// first) and a one-sided board facing the light: an open surface, which
// disappears from the map when the depth pass culls front faces. Every object lies
// inside the sphere `bounds`; the light's frustum is fitted around it, so the whole
// scene is in the map and no texel is wasted far outside it.
export const SCENE_URL = "/static/scenes/shadow-mapping.json";

// The shapes whose back faces no camera outside them sees: the camera pass culls them.
// The open ones (planes: the floor, the board) are seen from both sides.
const CLOSED_SHAPES = new Set(["cube", "sphere"]);
// Each shape's box in its own coordinates: the unit cube, flat for the plane (y = 0).
const SHAPE_BOX = { cube: [0.5, 0.5, 0.5], sphere: [0.5, 0.5, 0.5], plane: [0.5, 0, 0.5] };
const MARKER_COLOUR = [1.0, 0.9, 0.35];
const FRUSTUM_COLOUR = [1.0, 0.8, 0.3];
const MARKER_SCALE = 0.16; // the marker is a sphere of radius 0.08

const BLOCKER_TAPS = 8; // shadow-soft.glsl's discs
const FILTER_TAPS = 16;
const BLOCKER_SEED = 1705;
const FILTER_SEED = 2005;
// VSM's moments are filtered before they are read (the blur, then the bilinear lookup),
// so they need no more texels than the penumbra has: a map a quarter of mapSize's side
// (256² at the default 1024²), with a sixteenth of the fragments to draw and to blur.
const MOMENTS_DIVISOR = 4;
// VSM's blur: a box of 2r + 1 texels, r = BLUR_TEXELS · lightSize on a 256² moments map
// (the same part of the scene on any map).
const BLUR_TEXELS = 2;
// Chebyshev's minimum variance, in (depth / (far − near))²: σ ≥ 0.0045, 4 cm of this scene.
const MIN_VARIANCE = 2e-5;
const MAX_ERROR_SHOWN = 0.5; // |page − reference| shown white in view=error
const REFERENCE_URL = "/api/shadow-mapping/reference";
const SOFTNESS_MODES = ["pcf", "pcss", "vsm"]; // shadow-soft-<mode>.frag, one program each
const REFERENCE_MESSAGES = {
  failed: "shadowmap.status.failed", busy: "shadowmap.status.busy", computing: "shadowmap.status.computing", done: "shadowmap.status.done",
};
const REFERENCE_MODES = { visibility: 0, "ground-truth": 1, error: 2 };

export async function init(gl, { redraw }) {
  const fullScreen = "/static/shaders/fullscreen.vert";
  // What the defaults draw is compiled now; the soft shadows' programs, VSM's and the
  // reference views' when first used (.get()).
  const [sceneText, plain, lit, depth, flat, mapView, softPcf, softPcss, softVsm, moments, blur, referenceView] = await allPrograms(gl, [
    fetchText(SCENE_URL),
    loadPhong(gl),
    loadPhong(gl, "/static/shaders/shadow-lit.vert", "/static/shaders/shadow-lit.frag"),
    loadProgram(gl, "/static/shaders/shadow-position.vert", "/static/shaders/shadow-depth.frag"),
    loadProgram(gl, "/static/shaders/shadow-position.vert", "/static/shaders/flat-colour.frag"),
    loadProgram(gl, fullScreen, "/static/shaders/shadow-map-view.frag"),
    ...SOFTNESS_MODES.map((mode) => loadPhongOnDemand(gl, "/static/shaders/shadow-lit.vert", `/static/shaders/shadow-soft-${mode}.frag`)),
    loadProgramOnDemand(gl, "/static/shaders/shadow-position.vert", "/static/shaders/shadow-moments.frag"),
    loadProgramOnDemand(gl, fullScreen, "/static/shaders/shadow-moments-blur.frag"),
    loadProgramOnDemand(gl, fullScreen, "/static/shaders/shadow-reference-view.frag"),
  ]);
  const scene = JSON.parse(sceneText);
  const meshes = { cube: createMesh(gl, exampleCube), plane: createMesh(gl, examplePlane), sphere: createMesh(gl, exampleSphere) };
  const objects = scene.objects.map((object) => ({
    name: object.name, closed: CLOSED_SHAPES.has(object.shape), mesh: meshes[object.shape], model: placement(object),
    material: { ...object.material, alpha: 1 },
  }));
  const { ambient, diffuse, specular } = scene.light;
  return {
    scene, colours: { ambient, diffuse, specular }, objects, sphere: meshes.sphere, meshes: Object.values(meshes), redraw,
    plain, lit, soft: { pcf: softPcf, pcss: softPcss, vsm: softVsm }, depth, moments, blur, flat, mapView, referenceView,
    shadow: createShadowMap(gl), frustum: createFrustumLines(gl), variance: createVarianceMaps(gl),
    noise: createNoiseTexture(gl), discs: { blocker: poissonDisc(BLOCKER_TAPS, BLOCKER_SEED), filter: poissonDisc(FILTER_TAPS, FILTER_SEED) },
    visibility: createFramebuffer(gl), reference: createReference(gl),
  };
}

// Frees what init made (demo.reload() calls it on the state it replaces), and stops
// asking for the reference.
export function dispose(gl, state) {
  const { plain, lit, soft, depth, moments, blur, flat, mapView, referenceView, meshes, shadow, frustum, variance } = state;
  [plain, lit, depth, flat, mapView].forEach(({ program }) => gl.deleteProgram(program));
  [...Object.values(soft), moments, blur, referenceView].forEach((onDemand) => onDemand.delete());
  meshes.forEach((mesh) => deleteMesh(gl, mesh));
  [shadow, variance.moments, variance.blurred, state.visibility].forEach((target) => deleteFramebuffer(gl, target));
  gl.deleteSampler(shadow.viewSampler);
  gl.deleteTexture(state.noise);
  deleteReference(gl, state.reference);
  gl.deleteVertexArray(frustum.vao);
  gl.deleteBuffer(frustum.buffer);
}

// #region lightCamera
// The light as a camera looking at the scene's centre. Spot: a perspective
// projection whose field of view just holds the scene's bounding sphere.
// Directional: an orthographic box around that sphere (parallel rays, the
// direction from the position to the centre).
export function lightCamera(params, { centre, radius }) {
  const position = [params.lightX, params.lightY, params.lightZ];
  const distance = vec3.distance(position, centre);
  const overhead = Math.hypot(position[0] - centre[0], position[2] - centre[2]) < 1e-3;
  const view = mat4.lookAt(mat4.create(), position, centre, overhead ? [0, 0, -1] : [0, 1, 0]);
  const far = distance + radius;
  const projection = mat4.create();
  let near;
  if (params.light === "spot") {
    near = Math.max(distance - radius, 0.05); // a light inside the sphere cannot see all of it
    const fov = 2 * Math.asin(Math.min(radius / distance, 0.97));
    mat4.perspective(projection, fov, 1, near, far);
  } else {
    near = distance - radius;
    mat4.ortho(projection, -radius, radius, -radius, radius, near, far);
  }
  const viewProjection = mat4.multiply(mat4.create(), projection, view);
  // World → shadow-map texture space: s = B · P_light · V_light · world.
  const shadowMapMatrix = mat4.multiply(mat4.create(), BIAS_MATRIX, viewProjection);
  const towardsLight = vec3.normalize(vec3.create(), vec3.subtract(vec3.create(), position, centre));
  return { position, view, projection, viewProjection, shadowMapMatrix, near, far, distance, towardsLight };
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
  const light = lightCamera(params, state.scene.bounds);
  prepareShadowMap(gl, state.shadow, params.mapSize, params.filter);

  // Pass 1: the scene from the light, depth only, into the whole shadow map (vsm:
  // the moments too, then blurred).
  frame.timer.begin("depth-pass");
  if (params.softness === "vsm") {
    withTarget(gl, prepareVarianceMaps(gl, state, params), frame, () => momentsPass(gl, state, light, params));
  } else {
    withTarget(gl, state.shadow, frame, () => {
      gl.clear(gl.DEPTH_BUFFER_BIT);
      gl.enable(gl.DEPTH_TEST);
      drawDepthPass(gl, state.depth, state.objects, light, params);
    });
  }
  frame.timer.end();
  if (params.softness === "vsm") blurMoments(gl, state, frame, params);

  // Pass 2: the scene from the camera, into where demo.js wants the final image
  // (the canvas, or a buffer view's FBO), bound again by withTarget.
  gl.clearColor(...state.scene.background, 1.0);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);

  if (params.view === "shadow-map") {
    frame.timer.begin("shadow-map");
    showShadowMap(gl, state, light, params, mapViewport(frame.viewport));
    frame.timer.end();
  } else if (params.view === "light") {
    const square = mapViewport(frame.viewport);
    gl.viewport(...square);
    frame.timer.begin("camera-pass");
    drawCameraPass(gl, state, { view: light.view, projection: light.projection }, light, params);
    frame.timer.end();
  } else if (params.view !== "scene") {
    showVisibility(gl, state, frame, light); // ground-truth, error
  } else {
    frame.timer.begin("camera-pass");
    drawCameraPass(gl, state, frame, light, params);
    drawLightMarker(gl, state, frame, light);
    if (params.frustum === "on") drawFrustum(gl, state, frame, light);
    frame.timer.end();
    if (params.inset === "on") {
      frame.timer.begin("shadow-map");
      showShadowMap(gl, state, light, params, insetViewport(frame.viewport));
      frame.timer.end();
    }
  }
}
// #endregion

// #region depthPass
// The depth program writes no colour; the moments program writes (d, d²) too (vsm).
function drawDepthPass(gl, program, objects, light, params) {
  gl.useProgram(program.program);
  if (params.cullFrontInDepthPass === "on") {
    gl.enable(gl.CULL_FACE);
    gl.cullFace(gl.FRONT); // only the faces turned away from the light reach the map
  }
  const clip = mat4.create();
  for (const object of objects) {
    gl.uniformMatrix4fv(program.uniforms.clipMatrix, false, mat4.multiply(clip, light.viewProjection, object.model));
    drawSolid(object.mesh);
  }
  gl.disable(gl.CULL_FACE);
}
// #endregion

// #region cameraPass
// softness=pcf: shadow-lit.frag; pcss and vsm (and every visibility view): shadow-soft-<mode>.frag.
function drawCameraPass(gl, state, camera, light, params, visibilityOnly = false) {
  const { shadow, objects } = state;
  const soft = params.softness !== "pcf" || visibilityOnly;
  const program = soft ? state.soft[params.softness].get() : state.lit;
  program.use(camera, { ...state.colours, position: light.position });
  const u = program.uniforms;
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
  if (soft) setSoftShadowUniforms(gl, program.uniforms, state, light, params, visibilityOnly);
  // Closed objects first, without their back faces; then the open ones (the floor, the
  // board), whose hidden pixels fail the depth test before the fragment shader runs.
  gl.cullFace(gl.BACK);
  for (const object of objects.toSorted((a, b) => b.closed - a.closed)) {
    if (object.closed) gl.enable(gl.CULL_FACE);
    else gl.disable(gl.CULL_FACE);
    program.setObject(object.model, object.material);
    drawSolid(object.mesh);
  }
  gl.disable(gl.CULL_FACE);
  if (soft) unbindSoftShadowTextures(gl);
  gl.bindTexture(gl.TEXTURE_2D, null);
  gl.activeTexture(gl.TEXTURE0);
}
// #endregion

// #region softShadows
// `count` points of the unit disc, none closer to another than a spacing that
// shrinks only when darts keep missing (seeded dart throwing): a Poisson disc, even
// without a grid's rows. Generated once; shadow-soft.glsl turns it at every pixel.
export function poissonDisc(count, seed) {
  const next = random(seed);
  const points = [];
  let spacing = 0.75 * Math.sqrt((2 * Math.PI) / (Math.sqrt(3) * count)); // 3/4 of a hexagonal packing's
  for (let misses = 0; points.length < count; misses++) {
    const [r, angle] = [Math.sqrt(next()), 2 * Math.PI * next()];
    const point = [r * Math.cos(angle), r * Math.sin(angle)];
    if (points.every(([x, y]) => Math.hypot(x - point[0], y - point[1]) >= spacing)) points.push(point);
    if (misses > 1000) [spacing, misses] = [0.95 * spacing, 0];
  }
  return points;
}

// The depth, along the light's axis, of the scene's point nearest to the light: the
// least of its objects' boxes' corners (SHAPE_BOX, placed by each model), never before
// the near plane. No blocker is nearer, so PCSS's search need not reach further than
// where the cone from the receiver to the light crosses this depth.
export function nearestOccluder(light, objects) {
  let nearest = light.far;
  const corner = vec3.create();
  for (const { mesh, model } of objects) {
    const [x, y, z] = SHAPE_BOX[mesh.shape];
    for (let i = 0; i < 8; i++) {
      vec3.set(corner, i & 1 ? x : -x, i & 2 ? y : -y, i & 4 ? z : -z);
      vec3.transformMat4(corner, vec3.transformMat4(corner, corner, model), light.view);
      nearest = Math.min(nearest, -corner[2]);
    }
  }
  return Math.max(nearest, light.near);
}

// PCSS's and VSM's uniforms: the square light's side, the map's scale (P_L[0][0] / 2,
// texture units per world unit at distance 1), the nearest occluder's depth, the discs
// and rotations, the moments.
function setSoftShadowUniforms(gl, u, state, light, params, visibilityOnly) {
  gl.uniform1i(u.visibilityOnly, visibilityOnly ? 1 : 0);
  setLightDepthUniforms(gl, u, light);
  gl.uniform1f(u.lightSize, params.lightSize);
  gl.uniform1f(u.lightDistance, light.distance);
  gl.uniform1f(u.mapScale, light.projection[0] / 2);
  gl.uniform1f(u.nearestOccluder, nearestOccluder(light, state.objects));
  gl.uniform2fv(u.blockerDisc, state.discs.blocker.flat());
  gl.uniform2fv(u.filterDisc, state.discs.filter.flat());
  gl.uniform1f(u.minVariance, MIN_VARIANCE);
  gl.uniform1f(u.bleedReduction, params.bleedReduction);
  // The same depth texture without comparison: the blocker search reads the depths.
  gl.activeTexture(gl.TEXTURE2);
  gl.bindTexture(gl.TEXTURE_2D, state.shadow.depth);
  gl.bindSampler(2, state.shadow.viewSampler);
  gl.uniform1i(u.shadowDepth, 2);
  gl.activeTexture(gl.TEXTURE3);
  gl.bindTexture(gl.TEXTURE_2D, state.noise);
  gl.uniform1i(u.rotationNoise, 3);
  gl.activeTexture(gl.TEXTURE4);
  gl.bindTexture(gl.TEXTURE_2D, state.variance.moments.color);
  gl.uniform1i(u.moments, 4);
}

function unbindSoftShadowTextures(gl) {
  for (const unit of [4, 3, 2]) {
    gl.activeTexture(gl.TEXTURE0 + unit);
    gl.bindTexture(gl.TEXTURE_2D, null);
  }
  gl.bindSampler(2, null);
  gl.activeTexture(gl.TEXTURE1);
}

// The light's near and far planes and its kind, for shadow-light-depth.glsl.
function setLightDepthUniforms(gl, u, light) {
  gl.uniform1f(u.near, light.near);
  gl.uniform1f(u.far, light.far);
  gl.uniform1i(u.perspective, light.projection[11] !== 0 ? 1 : 0);
}
// #endregion

// #region varianceShadowMap
// VSM's moments: RG32F (32-bit floats: d² − d̄² loses to cancellation what RG16F's
// 11-bit mantissa cannot keep), rendered with EXT_color_buffer_float and read LINEAR
// where OES_texture_float_linear allows (else NEAREST), at momentsSize(): a quarter of
// the depth map's side. The moments' FBO has a depth attachment of its own, for the
// depth test; `blurred` is the ping-pong target.
function createVarianceMaps(gl) {
  const renderable = Boolean(gl.getExtension("EXT_color_buffer_float"));
  const filter = gl.getExtension("OES_texture_float_linear") ? "LINEAR" : "NEAREST";
  const moments = createFramebuffer(gl, { colors: [{ format: "RG32F", filter }], depth: { format: "DEPTH_COMPONENT24" } });
  const blurred = createFramebuffer(gl, { colors: [{ format: "RG32F", filter }], depth: null });
  return { moments, blurred, renderable, filter };
}

function prepareVarianceMaps(gl, { variance }, params) {
  if (!variance.renderable) throw new DemoError("error.extension", { name: "EXT_color_buffer_float" });
  const size = momentsSize(params);
  variance.moments.resize(size, size);
  variance.blurred.resize(size, size);
  return variance.moments;
}

// Where nothing is drawn the moments are those of the far plane, (1, 1).
function momentsPass(gl, state, light, params) {
  gl.clearColor(1, 1, 0, 0);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
  gl.enable(gl.DEPTH_TEST);
  const moments = state.moments.get();
  gl.useProgram(moments.program);
  setLightDepthUniforms(gl, moments.uniforms, light);
  drawDepthPass(gl, moments, state.objects, light, params);
}

export function momentsSize(params) {
  return params.mapSize / MOMENTS_DIVISOR;
}

export function blurRadius(params) {
  return Math.max(1, Math.round((BLUR_TEXELS * params.lightSize * momentsSize(params)) / 256));
}

// The separable blur: moments → blurred across, blurred → moments up.
function blurMoments(gl, state, frame, params) {
  const { moments, blurred } = state.variance;
  const blur = state.blur.get();
  const passes = [["blur-horizontal", moments, blurred, [1, 0]], ["blur-vertical", blurred, moments, [0, 1]]];
  gl.disable(gl.DEPTH_TEST);
  for (const [id, source, target, [x, y]] of passes) {
    frame.timer.begin(id);
    withTarget(gl, target, frame, () => {
      gl.useProgram(blur.program);
      gl.activeTexture(gl.TEXTURE0);
      gl.bindTexture(gl.TEXTURE_2D, source.color);
      gl.uniform1i(blur.uniforms.moments, 0);
      gl.uniform2f(blur.uniforms.texelStep, x / target.width, y / target.height);
      gl.uniform1i(blur.uniforms.radius, blurRadius(params));
      gl.drawArrays(gl.TRIANGLES, 0, 3);
      gl.bindTexture(gl.TEXTURE_2D, null);
    });
    frame.timer.end();
  }
  gl.enable(gl.DEPTH_TEST);
}
// #endregion

// #region groundTruth
// view=ground-truth | error: the page's visibility (shadow-soft-<mode>.frag, visibilityOnly)
// into an RGBA8 FBO of the view's size, then one full-screen pass that shows it, the
// server's reference, or |page − reference|; in view=error the statistics read both.
function showVisibility(gl, state, frame, light) {
  const { params } = frame;
  const { reference } = state;
  const program = state.referenceView.get();
  const [, , width, height] = frame.viewport;
  state.visibility.resize(width, height);
  frame.timer.begin("camera-pass");
  withTarget(gl, state.visibility, frame, () => {
    gl.clearColor(0, 0, 0, 0); // alpha 0: no surface
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    drawCameraPass(gl, state, frame, light, params, true);
  });
  frame.timer.end();
  const spot = params.light === "spot"; // the reference is the spot's square light
  const { lightX, lightY, lightZ, lightSize } = params;
  if (spot) requestReference(gl, reference, referenceUrl(REFERENCE_URL, frame, { lightX, lightY, lightZ, lightSize }), state.redraw);
  const ready = spot && reference.status === "done";
  frame.timer.begin("reference-view");
  gl.disable(gl.DEPTH_TEST);
  gl.useProgram(program.program);
  const u = program.uniforms;
  gl.activeTexture(gl.TEXTURE0);
  gl.bindTexture(gl.TEXTURE_2D, state.visibility.color);
  gl.uniform1i(u.visibility, 0);
  gl.activeTexture(gl.TEXTURE1);
  gl.bindTexture(gl.TEXTURE_2D, reference.texture);
  gl.uniform1i(u.reference, 1);
  gl.uniform1i(u.mode, REFERENCE_MODES[ready ? params.view : "visibility"]); // until it arrives: the page's own
  gl.uniform4fv(u.viewport, frame.viewport);
  gl.uniform1f(u.maxError, MAX_ERROR_SHOWN);
  gl.uniform3fv(u.background, state.scene.background);
  gl.drawArrays(gl.TRIANGLES, 0, 3);
  gl.bindTexture(gl.TEXTURE_2D, null);
  gl.activeTexture(gl.TEXTURE0);
  gl.bindTexture(gl.TEXTURE_2D, null);
  gl.enable(gl.DEPTH_TEST);
  frame.timer.end();
  if (params.view === "error" && ready) {
    reference.stats = visibilityStatistics(gl, state.visibility, reference.pixels);
    frame.bindOutput(); // the comparison read the visibility's FBO
  }
}

function visibilityStatistics(gl, target, pixels) {
  const { width, height } = target;
  const values = new Uint8Array(width * height * 4);
  gl.bindFramebuffer(gl.FRAMEBUFFER, target.framebuffer);
  gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, values);
  return compareWithReference(pixels, width, height, (x, y) => (values[4 * (y * width + x) + 3] < 128 ? null : values[4 * (y * width + x)] / 255));
}
// #endregion

// #region showShadowMap
// The depth texture as an image, in `viewport` (vsm: the moments pass's own). Depth
// test off: it is a picture over whatever is there.
function showShadowMap(gl, { mapView, shadow, variance }, light, params, viewport) {
  gl.viewport(...viewport);
  gl.scissor(...viewport);
  gl.disable(gl.DEPTH_TEST);
  gl.useProgram(mapView.program);
  gl.activeTexture(gl.TEXTURE1);
  gl.bindTexture(gl.TEXTURE_2D, params.softness === "vsm" ? variance.moments.depth : shadow.depth);
  gl.bindSampler(1, shadow.viewSampler); // compare mode NONE: read the stored depth itself
  gl.uniform1i(mapView.uniforms.depthMap, 1);
  gl.uniform4fv(mapView.uniforms.viewport, viewport);
  setLightDepthUniforms(gl, mapView.uniforms, light);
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
export function drawPlain(gl, { plain, objects, colours, scene }, frame) {
  gl.clearColor(...scene.background, 1.0);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
  gl.enable(gl.DEPTH_TEST);
  plain.use(frame, { ...colours, position: [frame.params.lightX, frame.params.lightY, frame.params.lightZ] });
  for (const object of objects) {
    plain.setObject(object.model, object.material);
    drawSolid(object.mesh);
  }
}

const showsReference = (params) => params.view === "ground-truth" || params.view === "error";

export function info(state, frame) {
  const { params } = frame;
  const { bounds } = state.scene;
  const light = lightCamera(params, bounds);
  const directional = params.light === "directional";
  return {
    light: {
      ...state.colours,
      type: params.light,
      position: light.position,
      target: bounds.centre,
      ...(directional && { direction: Array.from(light.towardsLight) }), // oracle.phong: a light from one direction
      view: Array.from(light.view),
      projection: Array.from(light.projection),
      shadowMapMatrix: Array.from(light.shadowMapMatrix),
      near: light.near,
      far: light.far,
      sceneRadius: bounds.radius, // the frustum is fitted to the sphere around target of this radius
    },
    mapSize: state.shadow.width || params.mapSize,
    biasMatrix: BIAS_MATRIX,
    background: state.scene.background,
    objects: state.objects.map((object) => objectInfo(object)),
    marker: { shape: "sphere", model: Array.from(markerModel(light)), colour: MARKER_COLOUR },
    mapViewport: ["shadow-map", "light"].includes(params.view) ? mapViewport(frame.viewport) : null,
    inset: params.view === "scene" && params.inset === "on" ? insetViewport(frame.viewport) : null,
    softness: {
      mode: params.softness,
      lightSize: params.lightSize,
      nearestOccluder: nearestOccluder(light, state.objects),
      blockerDisc: state.discs.blocker,
      filterDisc: state.discs.filter,
      rotationAngles: rotationAngles(),
      vsm: {
        format: "RG32F", mapSize: momentsSize(params), filter: state.variance.filter, blurRadius: blurRadius(params),
        minVariance: MIN_VARIANCE, bleedReduction: params.bleedReduction,
      },
    },
    // The views that show the reference say how it stands, with meanError and
    // correlation once view=error has compared (the others use none).
    reference: showsReference(params) ? { ...referenceInfo(state.reference), spot: params.light === "spot" } : null,
  };
}

// Under the canvas: the reference's progress and, in view=error, how the page's
// visibility compares; the reference is the spot light's square.
export function status(params, info, t) {
  const { reference } = info;
  if (!reference) return null;
  if (!reference.spot) return { text: t("shadowmap.status.spot-only") };
  if (params.view === "error" && reference.meanError !== undefined) {
    const { meanError, correlation, pixels } = reference;
    return { text: t("shadowmap.status.error", { mean: meanError.toFixed(3), correlation: correlation.toFixed(3), pixels }) };
  }
  return referenceStatus(reference, t, REFERENCE_MESSAGES);
}

export function formulaValues(params) {
  const n = Number(params.pcf);
  return {
    bias: params.bias.toFixed(4),
    slopeBias: params.slopeBias.toFixed(4),
    n: String(n),
    lookups: String(n * n),
    texel: (1 / params.mapSize).toPrecision(3),
    lightSize: params.lightSize.toFixed(2),
    bleedReduction: params.bleedReduction.toFixed(2),
    blur: String(2 * blurRadius(params) + 1),
  };
}

// Where bias stops hiding acne and where it starts detaching shadows, for the
// diagram's red marks (the lesson's text explains both).
const ACNE_BELOW = 0.001;
const PETER_PANNING_ABOVE = 0.01;
const BLOCKY_BELOW = 512;
// Below this bleedReduction VSM lights what overlapping casters shadow.
const BLEEDING_BELOW = 0.2;

// What the fragment stage filters with, for each softness.
function filterLines(params) {
  if (params.softness === "pcss") return `PCSS: w = (d_r − d_b) · ${params.lightSize} / d_b`;
  if (params.softness === "vsm") return `VSM: σ²/(σ² + (t − μ)²), bleedReduction ${params.bleedReduction}`;
  return `PCF ${params.pcf}×${params.pcf}`;
}

export function pipeline(params, t) {
  const vsm = params.softness === "vsm";
  return {
    "shadow-pass": {
      lines: vsm
        ? [`${momentsSize(params)}² RG32F (d, d²) = (mapSize / ${MOMENTS_DIVISOR})²`, t("diagram.shadow.blur", { size: 2 * blurRadius(params) + 1 })]
        : [`${params.mapSize}² DEPTH_COMPONENT24`, "drawBuffers([NONE])"],
      wrong: params.mapSize < BLOCKY_BELOW,
    },
    culling: params.cullFrontInDepthPass === "on"
      ? { lines: [t("diagram.shadow.depth-pass"), "cullFace(FRONT)"], wrong: true }
      : { lines: [t("diagram.shadow.depth-pass"), "disable(CULL_FACE)"], wrong: false },
    vertex: { lines: ["shadowCoord =", "B · P_L · V_L · M · v"], wrong: false },
    fragment: {
      lines: [`bias ${params.bias} + ${params.slopeBias}·tan θ`, filterLines(params)],
      // Without the slope term the steep faces (the column's) keep their acne.
      wrong: params.bias < ACNE_BELOW || params.bias > PETER_PANNING_ABOVE || params.slopeBias === 0
        || (vsm && params.bleedReduction < BLEEDING_BELOW),
    },
    sampler: {
      lines: vsm
        ? ["sampler2D RG32F (d, d²)"]
        : ["sampler2DShadow, LEQUAL", params.filter === "linear" ? "LINEAR (2×2)" : "NEAREST"],
      wrong: false,
    },
    framebuffer: { lines: [t("diagram.shadow.pass1"), t("diagram.shadow.pass2")], wrong: false },
  };
}
