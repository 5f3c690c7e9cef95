// Lección: Sombras proyectivas. Every caster is drawn a second time flattened onto
// the floor by the shadow matrix M of formula (2) (the "objeto sombra"), in a flat
// dark colour blended over the floor, clipped to the floor by the stencil buffer,
// never blended twice on one pixel, and pulled forward by gl.polygonOffset.
import { mat3, mat4, vec3 } from "gl-matrix";
import { createMesh, deleteMesh, drawSolid, exampleCube, examplePlane, exampleSphere } from "../core/geometry.js";
import { loadPhong } from "../core/phong.js";
import { allPrograms, loadProgram } from "../core/program.js";
import { matrixEntries, planeEntries } from "../core/formulas.js";
import { fromRows } from "../core/matrices.js";
import { BACKGROUND, matte, placed } from "../core/scene.js";
import { objectInfo } from "../core/sceneInfo.js";

// Near black: with shadowAlpha the floor shows through (lecture: «utilizando transparencia»).
export const SHADOW_COLOUR = [0.03, 0.03, 0.06];
export const MARKER_COLOUR = [1.0, 0.95, 0.55];

const LIGHT_COLOURS = {
  ambient: [0.25, 0.25, 0.25],
  diffuse: [0.85, 0.85, 0.85],
  specular: [0.6, 0.6, 0.6],
};

// A finite 5×5 floor with the background around it, so that a shadow that is not
// clipped visibly hangs past its edge. The casters stand on it or float above it;
// the L is non-convex (two boxes); the sphere is a curved receiver placed where the
// floating cube's shadow should fall on it. Every caster is lower than the lowest
// light the panel allows (lightY ≥ 2.6): a vertex above the light would project
// to the other side of it.
function buildScene(cube, plane, ball) {
  return [
    { name: "floor", mesh: plane, model: floorModel({ floorTiltX: 0, floorTiltZ: 0, floorHeight: 0 }), receiver: true,
      material: { ...matte(0.85, 0.85, 0.8), checkerTint: [0.3, 0.3, 0.32], checkerSize: 1 } },
    { name: "column", mesh: cube, model: placed([0.9, 1.1, -1.4], [0.45, 2.2, 0.45]), caster: true, material: matte(0.95, 0.55, 0.15) },
    { name: "l-post", mesh: cube, model: placed([-0.6, 0.95, 1.2], [0.5, 1.9, 0.6]), caster: true, material: matte(0.3, 0.6, 0.95) },
    { name: "l-base", mesh: cube, model: placed([0.325, 0.25, 1.2], [1.35, 0.5, 0.6]), caster: true, material: matte(0.3, 0.6, 0.95) },
    { name: "cube", mesh: cube, model: placed([0.3, 2.2, 0.55], [0.5, 0.3, 0.5]), caster: true, material: matte(0.9, 0.3, 0.35) },
    { name: "sphere", mesh: ball, model: placed([1.8, 0.55, 0.5], [1.1, 1.1, 1.1]), caster: true, material: { ...matte(0.9, 0.9, 0.9), specular: [0.7, 0.7, 0.7], shininess: 40 } },
  ];
}

// #region shadowMatrix
// Formula (2): M projects every point P onto the plane N·x + d = 0 along the line
// from the light L_P. Written out by hand, row by row; gl-matrix stores matrices
// column-major, so fromRows puts M[row][column] in m[4 * column + row].
export function shadowMatrix([Lx, Ly, Lz], [Nx, Ny, Nz, d]) {
  const NdotL = Nx * Lx + Ny * Ly + Nz * Lz;
  const rows = [
    [NdotL + d - Lx * Nx, -Lx * Ny, -Lx * Nz, -Lx * d],
    [-Ly * Nx, NdotL + d - Ly * Ny, -Ly * Nz, -Ly * d],
    [-Lz * Nx, -Lz * Ny, NdotL + d - Lz * Nz, -Lz * d],
    [-Nx, -Ny, -Nz, NdotL],
  ];
  return fromRows(rows);
}

// The M the shadow objects are drawn with. A directional light (lightType) is a light
// at infinity, homogeneous w = 0: formula (2) covers it too, but its matrix is the
// exercise «projective-directional», so the lesson has none of its own and draws with
// M = 0, which sends every vertex to (0, 0, 0, 0): no triangle covers a pixel.
const NO_SHADOW = new Float32Array(16);
function lessonShadowMatrix(params) {
  return isDirectional(params) ? NO_SHADOW : shadowMatrix(lightPosition(params), floorPlane(params));
}
// #endregion

const lightPosition = (params) => [params.lightX, params.lightY, params.lightZ];
const isDirectional = (params) => params.lightType === "directional";

// The receiver: the floor's plane N·x + d = 0, by default N = (0, 1, 0) and d = 0,
// i.e. y = 0. floorTiltX (about the x axis, then floorTiltZ about z) and floorHeight
// tilt and move the floor, and its plane: then M uses every entry of N and d.
function floorModel(params) {
  const model = mat4.fromTranslation(mat4.create(), [0, params.floorHeight, 0]);
  mat4.rotateX(model, model, (params.floorTiltX * Math.PI) / 180);
  mat4.rotateZ(model, model, (params.floorTiltZ * Math.PI) / 180);
  return mat4.scale(model, model, [5, 1, 5]);
}

// Its plane: N is the model's image of (0, 1, 0) (the y scale is 1), and the plane
// passes through (0, floorHeight, 0), so d = −N·(0, floorHeight, 0).
export function floorPlane(params) {
  const model = floorModel(params);
  const N = [model[4], model[5], model[6]];
  return [...N, 0 - params.floorHeight * N[1]];
}

// The scene's objects with the floor where the parameters put it.
const withFloor = (objects, params) => {
  const [floor, ...rest] = objects;
  return [{ ...floor, model: floorModel(params) }, ...rest];
};
// A directional light lies at infinity beyond the marker, seen from the origin: the
// homogeneous point (lightX, lightY, lightZ, 0). Its direction, towards the light, is
// those three numbers as they are (not of unit length).
const lightOf = (params) => ({
  position: lightPosition(params),
  ...(isDirectional(params) && { direction: lightPosition(params) }),
  ...LIGHT_COLOURS,
});

export async function init(gl) {
  const [phong, sun, flat, unlit] = await allPrograms(gl, [
    loadPhong(gl),
    loadPhong(gl, "/static/shaders/phong.vert", "/static/shaders/phong-directional.frag"),
    loadProgram(gl, "/static/shaders/shadow-object.vert", "/static/shaders/flat-colour.frag"),
    loadProgram(gl, "/static/shaders/unlit.vert", "/static/shaders/flat-colour.frag"),
  ]);
  const cube = createMesh(gl, exampleCube);
  const plane = createMesh(gl, examplePlane);
  const ball = createMesh(gl, exampleSphere);
  const objects = buildScene(cube, plane, ball);
  return { phong, sun, flat, unlit, ball, objects, meshes: [cube, plane, ball] };
}

// Frees what init made (demo.reload() calls it on the state it replaces).
export function dispose(gl, { phong, sun, flat, unlit, meshes }) {
  [phong, sun, flat, unlit].forEach(({ program }) => gl.deleteProgram(program));
  meshes.forEach((mesh) => deleteMesh(gl, mesh));
}

const markerModel = (params) => placed(lightPosition(params), [0.22, 0.22, 0.22]);

// An unlit program in one colour, with the camera: the shadow objects' (flat, which
// also takes M) or the marker's (unlit).
function useFlat(gl, { program, uniforms }, frame, colour) {
  gl.useProgram(program);
  gl.uniformMatrix4fv(uniforms.projectionMatrix, false, frame.projection);
  gl.uniformMatrix4fv(uniforms.viewMatrix, false, frame.view);
  gl.uniform4fv(uniforms.colour, colour);
}

// The Phong program for the light's type, in use with this frame's camera and light.
// The directional one takes the direction in eye space: the view's rotation turns it,
// without the translation (a direction is not a place).
function useLight(gl, { phong, sun }, frame) {
  const light = lightOf(frame.params);
  if (!isDirectional(frame.params)) {
    phong.use(frame, light);
    return phong;
  }
  sun.use(frame, light);
  const towardsLight = vec3.normalize(vec3.create(), light.direction);
  vec3.transformMat3(towardsLight, towardsLight, mat3.fromMat4(mat3.create(), frame.view));
  gl.uniform3fv(sun.uniforms.towardsLight, towardsLight);
  return sun;
}

function drawLit(phong, objects) {
  for (const object of objects) {
    phong.setObject(object.model, object.material);
    drawSolid(object.mesh);
  }
}

// The light marker is not a caster: a small bright sphere, unlit, at the light.
function drawMarker(gl, { unlit, ball }, frame) {
  useFlat(gl, unlit, frame, [...MARKER_COLOUR, 1]);
  gl.uniformMatrix4fv(unlit.uniforms.modelMatrix, false, markerModel(frame.params));
  drawSolid(ball);
}

// #region drawScene
export function draw(gl, state, frame) {
  const { params } = frame;
  const [floor, ...rest] = withFloor(state.objects, params);
  // 1. The receiver, writing 1 into the stencil wherever the floor is seen.
  frame.timer.begin("floor"); // timing=on: each pass's GPU time (core/timing.js)
  gl.clearColor(...BACKGROUND, 1.0);
  gl.clearStencil(0);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT | gl.STENCIL_BUFFER_BIT);
  gl.enable(gl.DEPTH_TEST);
  const phong = useLight(gl, state, frame);
  gl.enable(gl.STENCIL_TEST);
  gl.stencilFunc(gl.ALWAYS, 1, 0xff);
  if (params.stencil === "on") {
    gl.stencilOp(gl.KEEP, gl.KEEP, gl.REPLACE);
  } else {
    gl.stencilOp(gl.KEEP, gl.KEEP, gl.KEEP); // mistake: the floor is not marked
  }
  drawLit(phong, [floor]);
  frame.timer.end();

  // 2. The rest of the scene, lit as usual; the stencil is left alone.
  frame.timer.begin("scene");
  gl.stencilOp(gl.KEEP, gl.KEEP, gl.KEEP);
  drawLit(phong, rest);
  drawMarker(gl, state, frame);
  frame.timer.end();

  // 3. The shadow objects, last, over what is already there.
  frame.timer.begin("shadows");
  drawShadows(gl, state, frame);
  gl.disable(gl.STENCIL_TEST);
  frame.timer.end();
}
// #endregion

// #region drawShadows
function drawShadows(gl, { flat, objects }, frame) {
  const { params } = frame;
  const M = lessonShadowMatrix(params);
  useFlat(gl, flat, frame, [...SHADOW_COLOUR, params.shadowAlpha]);
  gl.uniformMatrix4fv(flat.uniforms.shadowMatrix, false, M);

  // Only where the stencil holds 1 (the floor). Without the floor marked, every
  // pixel holds 0: EQUAL 0 clips nothing and the shadow hangs past the edge.
  gl.stencilFunc(gl.EQUAL, params.stencil === "on" ? 1 : 0, 0xff);
  if (params.doubleBlend === "off") {
    gl.stencilOp(gl.KEEP, gl.KEEP, gl.INCR); // the first shadow fragment bumps the pixel: a second one fails
  } else {
    gl.stencilOp(gl.KEEP, gl.KEEP, gl.KEEP); // mistake: overlapping triangles blend again
  }
  gl.enable(gl.BLEND);
  gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA); // over operator, alpha = shadowAlpha
  gl.depthMask(false); // tested against the scene, but a shadow hides nothing
  if (params.polygonOffset === "on") {
    gl.enable(gl.POLYGON_OFFSET_FILL);
    gl.polygonOffset(-1.0, -1.0); // towards the camera: wins against its own coplanar floor
  }
  // A closed box flattened by M covers its shadow twice: with the faces that look at
  // the light and with those that look away (their projections turn the other way
  // round). Culling keeps one layer per box.
  gl.enable(gl.CULL_FACE);
  gl.cullFace(gl.BACK);

  for (const caster of objects.filter((object) => object.caster)) {
    gl.uniformMatrix4fv(flat.uniforms.modelMatrix, false, caster.model);
    drawSolid(caster.mesh); // the same mesh again, now through M
  }

  gl.disable(gl.CULL_FACE);
  gl.disable(gl.POLYGON_OFFSET_FILL);
  gl.depthMask(true);
  gl.disable(gl.BLEND);
}
// #endregion

// One plain pass of the same scene: everything lit once, no shadow objects, no stencil.
export function drawPlain(gl, state, frame) {
  gl.clearColor(...BACKGROUND, 1.0);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
  gl.enable(gl.DEPTH_TEST);
  drawLit(useLight(gl, state, frame), withFloor(state.objects, frame.params));
  drawMarker(gl, state, frame);
}

// The casters' model matrices, named as identifiers (the projective-rays exercise
// hands them to the student's shader as uniforms of these names).
const CASTER_NAMES = { column: "column", "l-post": "post", "l-base": "base", cube: "cube", sphere: "ball" };
const castersByName = (objects) =>
  Object.fromEntries(objects.filter((object) => object.caster).map((object) => [CASTER_NAMES[object.name], Array.from(object.model)]));

export function info({ objects }, frame) {
  const { params } = frame;
  return {
    light: lightOf(params),
    background: BACKGROUND,
    plane: floorPlane(params),
    shadowMatrix: Array.from(lessonShadowMatrix(params)), // as the lesson's own shader gets it
    shadowColour: SHADOW_COLOUR,
    shadowAlpha: params.shadowAlpha,
    casters: castersByName(objects),
    objects: [
      ...withFloor(objects, params).map((object) => ({
        ...objectInfo(object),
        caster: Boolean(object.caster),
        receiver: Boolean(object.receiver),
      })),
      { name: "light", shape: "sphere", model: Array.from(markerModel(params)), material: {}, colour: MARKER_COLOUR,
        caster: false, receiver: false, transparent: false },
    ],
  };
}

// The live 4×4 numbers of M for the current light; a directional light's are the
// exercise's to find, shown as «?».
export function formulaValues(params) {
  const entries = matrixEntries(lessonShadowMatrix(params));
  const values = isDirectional(params) ? Object.fromEntries(Object.keys(entries).map((key) => [key, "?"])) : entries;
  return { ...values, ...planeEntries(floorPlane(params)),
           lx: params.lightX.toFixed(1), ly: params.lightY.toFixed(1), lz: params.lightZ.toFixed(1) };
}

// Under the canvas, for a directional light only: why its shadow is not drawn.
export function status(params, info, t) {
  return isDirectional(params) ? { text: t("projective.status.directional") } : null;
}

// What each stage of the pipeline diagram does to the shadow objects.
export function pipeline(params, t) {
  const clip = params.stencil === "on";
  const guard = params.doubleBlend === "off";
  const offset = params.polygonOffset === "on";
  return {
    vertex: { lines: ["projection · view ·", isDirectional(params) ? "0 · model" : "M · model"], wrong: false },
    culling: { lines: ["cullFace(BACK)"], wrong: false },
    stencil: {
      lines: [`stencilFunc(EQUAL, ${clip ? 1 : 0}, 0xff)`, `stencilOp(KEEP, KEEP, ${guard ? "INCR" : "KEEP"})`],
      wrong: !clip || !guard,
    },
    depth: {
      lines: [offset ? "polygonOffset(-1, -1)" : "disable(POLYGON_OFFSET_FILL)", "depthMask(false)"],
      wrong: !offset,
    },
    blending: { lines: ["SRC_ALPHA,", `ONE_MINUS_SRC_ALPHA (α = ${params.shadowAlpha.toFixed(2)})`], wrong: false },
    framebuffer: { lines: [t("projective.diagram.order")], wrong: false },
  };
}
