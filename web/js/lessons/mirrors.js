// Lección: Espejos. A finite planar mirror (a patch of the floor or a wall mirror)
// drawn by the lecture's two methods: render-to-texture with a reflected camera,
// and «espejo por simetría» with the stencil buffer in the lecture's five steps.
// Both draw the reflected scene with mirror-reflected.frag, which clips it against
// the mirror's plane: nothing behind the mirror may show in it.
import { mat4, vec3 } from "gl-matrix";
import { createFramebuffer, deleteFramebuffer, withTarget } from "../core/framebuffer.js";
import { createMesh, deleteMesh, drawSolid, exampleCube, examplePlane, exampleSphere } from "../core/geometry.js";
import { loadPhong } from "../core/phong.js";
import { allPrograms, loadProgram } from "../core/program.js";
import { matrixEntries, planeEntries } from "../core/formulas.js";
import { BIAS_MATRIX, fromRows } from "../core/matrices.js";
import { BACKGROUND, matte, placed } from "../core/scene.js";
import { objectInfo } from "../core/sceneInfo.js";

// The glass's own colour: mirrorAlpha of it goes over the reflection (over operator).
export const MIRROR_TINT = [0.7, 0.82, 0.9];

const IDENTITY = mat4.create();

const LIGHT = {
  position: [2.0, 4.5, 2.5],
  ambient: [0.25, 0.25, 0.25],
  diffuse: [0.85, 0.85, 0.85],
  specular: [0.6, 0.6, 0.6],
};

// The two mirrors: the unit plane (facing +Y) scaled to `size`, tipped `pitch` degrees
// about X and moved to `centre`, and the unit normal N it then faces along. The floor
// mirror is a pane lying 0.02 above the floor (so the floor is behind it); the wall
// mirror stands at z = −1.8, facing +Z, with the floor and one box behind its plane.
export const MIRRORS = {
  floor: { centre: [0.2, 0.02, 0.7], size: [2.6, 1, 2.2], pitch: 0, normal: [0, 1, 0] },
  wall: { centre: [0.2, 1.15, -1.8], size: [3.2, 1, 2.1], pitch: 90, normal: [0, 0, 1] },
};
const ORIGIN = [0, 0, 0]; // what vec3.rotateX and rotateY turn a direction about

// Boxes and a ball in front of both mirrors, some partly outside their extent,
// and the green box behind the wall mirror's plane.
function buildScene(cube, plane, ball) {
  return [
    { name: "floor", mesh: plane, model: placed([0, 0, 0], [6, 1, 6]),
      material: { ...matte(0.85, 0.85, 0.8), checkerTint: [0.3, 0.3, 0.32], checkerSize: 1 } },
    { name: "column", mesh: cube, model: placed([-1.0, 0.9, -1.0], [0.5, 1.8, 0.5]), material: matte(0.3, 0.55, 0.95) },
    { name: "box", mesh: cube, model: placed([1.45, 0.35, 0.5], [0.7, 0.7, 0.7]), material: matte(0.95, 0.55, 0.15) },
    { name: "ball", mesh: ball, model: placed([-0.3, 0.5, 0.9], [1, 1, 1]),
      material: { ...matte(0.9, 0.3, 0.35), specular: [0.7, 0.7, 0.7], shininess: 40 } },
    { name: "behind", mesh: cube, model: placed([1.75, 0.45, -2.45], [0.9, 0.9, 0.9]), material: matte(0.35, 0.8, 0.4) },
  ];
}

// #region reflectionMatrix
// The symmetry about the plane N·x + d = 0 (|N| = 1): x' = x − 2 (N·x + d) N, i.e.
// R = I − 2 N Nᵀ with translation −2 d N. Written row by row; gl-matrix is
// column-major, so fromRows puts R[row][column] in m[4 * column + row]. R·R = I
// and det R = −1: it turns the winding of every triangle round.
export function reflectionMatrix([Nx, Ny, Nz, d]) {
  const rows = [
    [1 - 2 * Nx * Nx, -2 * Nx * Ny, -2 * Nx * Nz, -2 * Nx * d],
    [-2 * Ny * Nx, 1 - 2 * Ny * Ny, -2 * Ny * Nz, -2 * Ny * d],
    [-2 * Nz * Nx, -2 * Nz * Ny, 1 - 2 * Nz * Nz, -2 * Nz * d],
    [0, 0, 0, 1],
  ];
  return fromRows(rows);
}
// #endregion

export async function init(gl) {
  const [phong, reflected, flat, mirrorTexture, textureView] = await allPrograms(gl, [
    loadPhong(gl),
    loadPhong(gl, "/static/shaders/phong.vert", "/static/shaders/mirror-reflected.frag"),
    loadProgram(gl, "/static/shaders/unlit.vert", "/static/shaders/flat-colour.frag"),
    loadProgram(gl, "/static/shaders/mirror-texture.vert", "/static/shaders/mirror-texture.frag"),
    loadProgram(gl, "/static/shaders/fullscreen.vert", "/static/shaders/mirror-texture-view.frag"),
  ]);
  const cube = createMesh(gl, exampleCube);
  const planeMesh = createMesh(gl, examplePlane);
  const ball = createMesh(gl, exampleSphere);
  const objects = buildScene(cube, planeMesh, ball);
  // The reflection texture is resampled onto the mirror: read bilinearly (LINEAR).
  const target = createFramebuffer(gl, { colors: [{ format: "RGBA8", filter: "LINEAR" }] });
  return { phong, reflected, flat, mirrorTexture, textureView, objects, planeMesh, meshes: [cube, planeMesh, ball], target };
}

// Frees what init made (demo.reload() calls it on the state it replaces).
export function dispose(gl, { phong, reflected, flat, mirrorTexture, textureView, meshes, target }) {
  [phong, reflected, flat, mirrorTexture, textureView].forEach(({ program }) => gl.deleteProgram(program));
  meshes.forEach((mesh) => deleteMesh(gl, mesh));
  deleteFramebuffer(gl, target);
}

// The mirror leant mirrorTilt degrees about its horizontal axis (X) and turned mirrorTurn
// about the vertical, both through its centre c, with its normal N turned alike: its plane
// N·x + d = 0 has d = −N·c. Then moved mirrorOffset along N: the floor mirror up, a pool's
// surface with the scene standing in it; the wall mirror forwards. d goes down by as much.
function mirrorOf(params) {
  const { centre, size, pitch, normal } = MIRRORS[params.mirror];
  const leant = vec3.rotateX(vec3.create(), normal, ORIGIN, (params.mirrorTilt * Math.PI) / 180);
  const [Nx, Ny, Nz] = vec3.rotateY(leant, leant, ORIGIN, (params.mirrorTurn * Math.PI) / 180);
  const model = placed(centre, size, { yawDegrees: params.mirrorTurn, pitchDegrees: pitch + params.mirrorTilt });
  const offset = params.mirrorOffset;
  const moved = mat4.fromTranslation(mat4.create(), [Nx * offset, Ny * offset, Nz * offset]);
  const d = -vec3.dot([Nx, Ny, Nz], centre);
  return { model: mat4.multiply(moved, moved, model), plane: [Nx, Ny, Nz, d - offset] };
}

function drawLit(phong, objects, transform = IDENTITY) {
  const model = mat4.create();
  for (const object of objects) {
    phong.setObject(mat4.multiply(model, transform, object.model), object.material);
    drawSolid(object.mesh);
  }
}

// The mirror's quad in one flat colour (alpha included).
function drawMirrorFlat(gl, { flat, planeMesh }, frame, colour) {
  gl.useProgram(flat.program);
  gl.uniformMatrix4fv(flat.uniforms.projectionMatrix, false, frame.projection);
  gl.uniformMatrix4fv(flat.uniforms.viewMatrix, false, frame.view);
  gl.uniformMatrix4fv(flat.uniforms.modelMatrix, false, mirrorOf(frame.params).model);
  gl.uniform4fv(flat.uniforms.colour, colour);
  drawSolid(planeMesh);
}

// The reflected scene, clipped to what is in front of the mirror. `camera` is the
// camera it is drawn with, `transform` what is applied to every object (R or I)
// and `light` the light as that camera must see it.
function drawReflected(gl, { reflected, objects }, camera, transform, light, plane) {
  reflected.use(camera, { ...LIGHT, position: light });
  gl.uniformMatrix4fv(reflected.uniforms.reflection, false, transform);
  gl.uniform4fv(reflected.uniforms.clipPlane, plane);
  drawLit(reflected, objects, transform);
}

// #region drawScene
export function draw(gl, state, frame) {
  const { params } = frame;
  if (params.view === "mirror-texture") {
    frame.timer.begin("reflection-texture"); // timing=on: each pass's GPU time (core/timing.js)
    renderReflectionTexture(gl, state, frame);
    frame.timer.end();
    frame.timer.begin("texture-view");
    showReflectionTexture(gl, state, frame);
    frame.timer.end();
  } else if (params.method === "texture") {
    drawWithTexture(gl, state, frame);
  } else {
    drawWithStencil(gl, state, frame);
  }
}
// #endregion

// #region stencilMirror
function drawWithStencil(gl, state, frame) {
  const { phong, objects } = state;
  const { params } = frame;
  const { plane } = mirrorOf(params);
  const R = reflectionMatrix(plane);
  // 1. The mirror into the stencil buffer only: 1 wherever its front is seen.
  frame.timer.begin("mirror-stencil");
  gl.clearColor(...BACKGROUND, 1.0);
  gl.clearStencil(0);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT | gl.STENCIL_BUFFER_BIT);
  gl.enable(gl.DEPTH_TEST);
  gl.enable(gl.CULL_FACE);
  gl.cullFace(gl.BACK); // the mirror has one side: from behind it reflects nothing
  gl.enable(gl.STENCIL_TEST);
  gl.stencilFunc(gl.ALWAYS, 1, 0xff);
  gl.stencilOp(gl.KEEP, gl.KEEP, gl.REPLACE);
  gl.colorMask(false, false, false, false);
  gl.depthMask(false);
  drawMirrorFlat(gl, state, frame, [...MIRROR_TINT, 1]);
  gl.colorMask(true, true, true, true);
  gl.depthMask(true);
  frame.timer.end();

  // 2. The scene transformed by R, only where the stencil holds 1 (stencil=off:
  // everywhere). R turns every triangle's winding round: what faces the camera is
  // now clockwise. The light is mirrored too, so the reflection is lit like the scene.
  frame.timer.begin("reflection");
  gl.stencilFunc(params.stencil === "on" ? gl.EQUAL : gl.ALWAYS, 1, 0xff);
  gl.stencilOp(gl.KEEP, gl.KEEP, gl.KEEP);
  gl.frontFace(gl.CW);
  const mirroredLight = vec3.transformMat4(vec3.create(), LIGHT.position, R);
  drawReflected(gl, state, frame, R, mirroredLight, plane);
  gl.frontFace(gl.CCW);
  frame.timer.end();

  // 3. The stencil test off. The mirror's depth goes in (no colour): the glass is
  // in front of the reflection, and the real things behind the mirror stay hidden.
  frame.timer.begin("mirror-depth");
  gl.disable(gl.STENCIL_TEST);
  gl.colorMask(false, false, false, false);
  drawMirrorFlat(gl, state, frame, [...MIRROR_TINT, 1]);
  gl.colorMask(true, true, true, true);
  frame.timer.end();

  // 4. The normal scene.
  frame.timer.begin("scene");
  phong.use(frame, LIGHT);
  drawLit(phong, objects);
  frame.timer.end();

  // 5. The mirror with transparency: over operator, alpha = mirrorAlpha, pulled
  // forward to pass the depth test against its own depth from step 3.
  frame.timer.begin("mirror");
  gl.enable(gl.BLEND);
  gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
  gl.enable(gl.POLYGON_OFFSET_FILL);
  gl.polygonOffset(-1.0, -1.0);
  gl.depthMask(false);
  drawMirrorFlat(gl, state, frame, [...MIRROR_TINT, params.mirrorAlpha]);
  gl.depthMask(true);
  gl.disable(gl.POLYGON_OFFSET_FILL);
  gl.disable(gl.BLEND);
  gl.disable(gl.CULL_FACE);
  frame.timer.end();
}
// #endregion

// The reflected camera: V · R sees the real scene as the mirror shows it.
function reflectedCamera(frame) {
  const R = reflectionMatrix(mirrorOf(frame.params).plane);
  const view = mat4.multiply(mat4.create(), frame.view, R);
  // World → the texture's [0, 1] coordinates: B · P · V · R.
  const textureMatrix = mat4.multiply(mat4.create(), BIAS_MATRIX, mat4.multiply(mat4.create(), frame.projection, view));
  return { view, projection: frame.projection, textureMatrix };
}

// #region textureMirror
// Pass 1: the real scene from the reflected camera into a textureSize² colour
// texture (a framebuffer object), clipped at the mirror's plane; then back to
// where demo.js wants the final image (the canvas, or a buffer view's FBO).
function renderReflectionTexture(gl, state, frame) {
  const { target } = state;
  const { params } = frame;
  target.resize(params.textureSize, params.textureSize);
  const camera = reflectedCamera(frame);
  withTarget(gl, target, frame, () => {
    gl.clearColor(...BACKGROUND, 1.0);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.enable(gl.CULL_FACE);
    gl.cullFace(gl.BACK);
    gl.frontFace(gl.CW); // V · R mirrors the image: the winding turns round here too
    drawReflected(gl, state, camera, IDENTITY, LIGHT.position, mirrorOf(params).plane);
    gl.frontFace(gl.CCW);
    gl.disable(gl.CULL_FACE);
  });
}

// Pass 2: the scene from the camera, then the mirror with the texture projected.
function drawWithTexture(gl, state, frame) {
  const { phong, objects, mirrorTexture: program, planeMesh, target } = state;
  frame.timer.begin("reflection-texture");
  renderReflectionTexture(gl, state, frame);
  frame.timer.end();
  frame.timer.begin("scene");
  gl.clearColor(...BACKGROUND, 1.0);
  gl.clearStencil(0);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT | gl.STENCIL_BUFFER_BIT);
  gl.enable(gl.DEPTH_TEST);
  gl.enable(gl.CULL_FACE);
  gl.cullFace(gl.BACK);
  phong.use(frame, LIGHT);
  drawLit(phong, objects);
  frame.timer.end();

  frame.timer.begin("mirror");
  const u = program.uniforms;
  gl.useProgram(program.program);
  gl.uniformMatrix4fv(u.projectionMatrix, false, frame.projection);
  gl.uniformMatrix4fv(u.viewMatrix, false, frame.view);
  gl.uniformMatrix4fv(u.modelMatrix, false, mirrorOf(frame.params).model);
  gl.uniformMatrix4fv(u.textureMatrix, false, reflectedCamera(frame).textureMatrix);
  gl.uniform3fv(u.tint, MIRROR_TINT);
  gl.uniform1f(u.mirrorAlpha, frame.params.mirrorAlpha);
  gl.activeTexture(gl.TEXTURE1);
  gl.bindTexture(gl.TEXTURE_2D, target.color);
  gl.uniform1i(u.reflectionTexture, 1);
  drawSolid(planeMesh);
  gl.bindTexture(gl.TEXTURE_2D, null);
  gl.activeTexture(gl.TEXTURE0);
  gl.disable(gl.CULL_FACE);
  frame.timer.end();
}
// #endregion

// view=mirror-texture: the texture itself, stretched over the view.
function showReflectionTexture(gl, { textureView, target }, frame) {
  gl.clearColor(...BACKGROUND, 1.0);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT | gl.STENCIL_BUFFER_BIT);
  gl.disable(gl.DEPTH_TEST);
  gl.useProgram(textureView.program);
  gl.activeTexture(gl.TEXTURE1);
  gl.bindTexture(gl.TEXTURE_2D, target.color);
  gl.uniform1i(textureView.uniforms.reflectionTexture, 1);
  gl.uniform4fv(textureView.uniforms.viewport, frame.viewport);
  gl.drawArrays(gl.TRIANGLES, 0, 3);
  gl.bindTexture(gl.TEXTURE_2D, null);
  gl.activeTexture(gl.TEXTURE0);
  gl.enable(gl.DEPTH_TEST);
}

// One plain pass of the same scene: every object lit once and the mirror as an
// opaque flat quad; no reflection, no stencil, no texture.
export function drawPlain(gl, state, frame) {
  gl.clearColor(...BACKGROUND, 1.0);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
  gl.enable(gl.DEPTH_TEST);
  state.phong.use(frame, LIGHT);
  drawLit(state.phong, state.objects);
  drawMirrorFlat(gl, state, frame, [...MIRROR_TINT, 1]);
}

// compare=1: both methods side by side, for the same camera.
export function views(params) {
  if (!params.compare) return [{ params: {} }];
  return ["texture", "stencil"].map((method) => ({ params: { method }, label: `mirrors.compare.${method}` }));
}

// The mirror's corners: the unit square's (±0.5, 0, ±0.5) through its model.
function corners(model) {
  return [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]].map(([x, z]) =>
    Array.from(vec3.transformMat4(vec3.create(), [x, 0, z], model)));
}

// Three of them counter-clockwise seen from the mirror's front, p0, p1, p2: what the
// mirror-three-points exercise gives the student's shader.
function frontCorners(model) {
  const [p0, , p2, p1] = corners(model);
  return { p0, p1, p2 };
}

export function info({ objects }, frame) {
  const { params } = frame;
  const mirror = mirrorOf(params);
  const R = reflectionMatrix(mirror.plane);
  return {
    light: { ...LIGHT },
    mirroredLight: Array.from(vec3.transformMat4(vec3.create(), LIGHT.position, R)),
    background: BACKGROUND,
    method: params.method,
    textureSize: params.textureSize,
    mirror: { plane: [...mirror.plane], corners: corners(mirror.model), ...frontCorners(mirror.model), tint: MIRROR_TINT,
      alpha: params.mirrorAlpha },
    reflection: Array.from(R),
    objects: [
      ...objects.map((object) => objectInfo(object)),
      { name: "mirror", shape: "plane", model: Array.from(mirror.model), material: {}, colour: MIRROR_TINT,
        mirror: true, transparent: false },
    ],
  };
}

// The live numbers of R for the current mirror.
export function formulaValues(params) {
  const { plane } = mirrorOf(params);
  return { ...matrixEntries(reflectionMatrix(plane)), ...planeEntries(plane) };
}

// What each stage of the pipeline diagram does to the reflected scene.
export function pipeline(params, t) {
  const clip = params.stencil === "on";
  if (params.method === "texture" && !params.compare) {
    return {
      vertex: { lines: ["projection · view · R ·", "model (FBO)"], wrong: false },
      culling: { lines: ["frontFace(CW)", "cullFace(BACK)"], wrong: false },
      fragment: { lines: [t("mirrors.diagram.clip")], wrong: false },
      framebuffer: { lines: [t("mirrors.diagram.texture"), `${params.textureSize}²`], wrong: false },
    };
  }
  return {
    vertex: { lines: ["projection · view ·", "R · model"], wrong: false },
    culling: { lines: ["frontFace(CW)", "cullFace(BACK)"], wrong: false },
    fragment: { lines: [t("mirrors.diagram.clip")], wrong: false },
    stencil: { lines: [clip ? "stencilFunc(EQUAL, 1, 0xff)" : "stencilFunc(ALWAYS, 1, 0xff)", "stencilOp(KEEP, KEEP, KEEP)"], wrong: !clip },
    depth: { lines: ["depthFunc(LESS)"], wrong: false },
    blending: { lines: ["SRC_ALPHA,", `ONE_MINUS_SRC_ALPHA (α = ${params.mirrorAlpha.toFixed(2)})`], wrong: false },
    framebuffer: { lines: [t("mirrors.diagram.order")], wrong: false },
  };
}
