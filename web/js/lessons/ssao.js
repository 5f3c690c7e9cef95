// Lección: Ambient occlusion. Screen-space ambient occlusion in the lecture's four
// steps: (1) the scene's normal and depth per pixel into an FBO, (2) each pixel's
// occlusion from neighbours sampled at random, max(0, dot(n, v)) · 1/(1 + d), into
// an FBO of its own, (3) that occlusion smoothed into another FBO, (4) Phong whose
// constant ambient term is attenuated by it. The scene (web/scenes/ssao.json) is
// also read by the server, which ray-traces the reference the SSAO is compared with
// (asked for through core/reference.js, compared in ssao-statistics.js).
import { DemoError } from "../core/errors.js";
import { createFramebuffer, deleteFramebuffer, withTarget } from "../core/framebuffer.js";
import { createMesh, deleteMesh, drawSolid, exampleCube, examplePlane, exampleSphere } from "../core/geometry.js";
import { loadPhong } from "../core/phong.js";
import { allPrograms, fetchText, loadProgram } from "../core/program.js";
import { createNoiseTexture, random, rotationAngles } from "../core/rotationNoise.js"; // the 4×4 rotations, tiled (ssao-blur.frag averages that block)
import { placement } from "../core/scene.js";
import { objectInfo } from "../core/sceneInfo.js";
import { createReference, deleteReference, referenceInfo, referenceStatus, referenceUrl, requestReference } from "../core/reference.js";
import { compareWithReference, statisticsStatus } from "./ssao-statistics.js";

export const SCENE_URL = "/static/scenes/ssao.json";
const REFERENCE_ROUTE = "/api/ssao/reference"; // server/references/routes.py
const REFERENCE_MESSAGES = { failed: "ssao.status.failed", busy: "ssao.status.busy", computing: "ssao.status.computing", done: "ssao.status.done" };

const KERNEL_SEED = 1221;
const MAX_ERROR_SHOWN = 0.5; // |SSAO − reference| shown white in view=error

const VIEW_MODES = { normals: 0, depth: 1, "ao-raw": 2, "ao-blurred": 2, "ground-truth": 3, error: 4 };

// #region sampleKernel
// `count` offsets in the unit disk, one per stratum of radius so that they cover
// it evenly, denser near the centre (r = 0.1 + 0.9 s²): near neighbours are the
// ones that occlude most, 1/(1 + d). ssao.frag scales them by the radius.
export function sampleKernel(count, seed = KERNEL_SEED) {
  const next = random(seed);
  return Array.from({ length: count }, (_, i) => {
    const angle = 2 * Math.PI * next();
    const s = (i + next()) / count;
    const r = 0.1 + 0.9 * s * s;
    return [r * Math.cos(angle), r * Math.sin(angle)];
  });
}
// #endregion

function materialOf({ ambient, diffuse, specular, shininess }) {
  return { ambient, diffuse, specular, shininess, alpha: 1 };
}

export async function init(gl, { redraw }) {
  // Float colour attachments (the G-buffer's RGBA16F and R32F) need this extension in WebGL 2.
  if (!gl.getExtension("EXT_color_buffer_float")) throw new DemoError("error.extension", { name: "EXT_color_buffer_float" });
  const vertex = "/static/shaders/phong.vert";
  const fullScreen = "/static/shaders/fullscreen.vert";
  const [sceneText, phong, geometry, lit, occlusion, blur, bufferView] = await allPrograms(gl, [
    fetchText(SCENE_URL),
    loadPhong(gl),
    loadPhong(gl, vertex, "/static/shaders/ssao-geometry.frag"),
    loadPhong(gl, vertex, "/static/shaders/ssao-lit.frag"),
    loadProgram(gl, fullScreen, "/static/shaders/ssao.frag"),
    loadProgram(gl, fullScreen, "/static/shaders/ssao-blur.frag"),
    loadProgram(gl, fullScreen, "/static/shaders/ssao-view.frag"),
  ]);
  const scene = JSON.parse(sceneText);
  const meshes = { cube: createMesh(gl, exampleCube), plane: createMesh(gl, examplePlane), sphere: createMesh(gl, exampleSphere) };
  const objects = scene.objects.map((object) => ({
    name: object.name, mesh: meshes[object.shape], model: placement(object), material: materialOf(object.material),
  }));
  const reference = createReference(gl);
  return {
    scene, light: scene.light, objects, meshes, phong, geometry, lit, occlusion, blur, bufferView, reference, redraw,
    noise: createNoiseTexture(gl),
    gBuffer: createFramebuffer(gl, { colors: [{ format: "RGBA16F" }, { format: "R32F" }] }), // normal, depth
    rawOcclusion: occlusionBuffer(gl),
    blurredOcclusion: occlusionBuffer(gl),
    kernels: new Map(),
  };
}

// Frees what init made (demo.reload() calls it on the state it replaces), and stops
// asking for the reference.
export function dispose(gl, state) {
  const { phong, geometry, lit, occlusion, blur, bufferView, meshes, reference } = state;
  [phong, geometry, lit, occlusion, blur, bufferView].forEach(({ program }) => gl.deleteProgram(program));
  Object.values(meshes).forEach((mesh) => deleteMesh(gl, mesh));
  deleteReference(gl, reference);
  gl.deleteTexture(state.noise);
  [state.gBuffer, state.rawOcclusion, state.blurredOcclusion].forEach((target) => deleteFramebuffer(gl, target));
}

// An R8 occlusion buffer. The canvas reads it with LINEAR filtering: bilinear
// upsampling when it is half the size; passes 2 and 3 read texel centres, exact.
const occlusionBuffer = (gl) => createFramebuffer(gl, { colors: [{ format: "R8", filter: "LINEAR" }], depth: null });

function drawObjects(program, objects) {
  for (const object of objects) {
    program.setObject(object.model, object.material);
    drawSolid(object.mesh);
  }
}

function kernelFor(state, samples) {
  if (!state.kernels.has(samples)) state.kernels.set(samples, new Float32Array(sampleKernel(samples).flat()));
  return state.kernels.get(samples);
}

// The size of SSAO's buffers for this view: its own, or half of it on each side
// (aoResolution=half: a quarter of the pixels for passes 1 to 3).
export function aoSize({ viewport, params }) {
  const scale = params.aoResolution === "half" ? 0.5 : 1;
  return [Math.ceil(viewport[2] * scale), Math.ceil(viewport[3] * scale)];
}

// A pass into one of SSAO's FBOs, which cover this view only (at aoSize), then back
// to where demo.js wants the view's image (the canvas, or a buffer view's FBO).
function drawInto(gl, target, frame, pass) {
  target.resize(...aoSize(frame));
  withTarget(gl, target, frame, pass);
}

function bindTexture(gl, unit, texture, location) {
  gl.activeTexture(gl.TEXTURE0 + unit);
  gl.bindTexture(gl.TEXTURE_2D, texture);
  gl.uniform1i(location, unit);
}

function setPositionUniforms(gl, { uniforms: u }, state, frame) {
  bindTexture(gl, 0, state.gBuffer.colors[0], u.normals);
  bindTexture(gl, 1, state.gBuffer.colors[1], u.eyeDepth);
  gl.uniform2f(u.projectionScale, frame.projection[0], frame.projection[5]);
  gl.uniform2fv(u.viewportSize, aoSize(frame));
}

// #region drawScene
export function draw(gl, state, frame) {
  const { params } = frame;
  if (params.view === "no-ao") {
    frame.timer.begin("no-ao"); // timing=on: each pass's GPU time (core/timing.js)
    drawPlain(gl, state, frame); // the course's Phong: a constant ambient
    frame.timer.end();
    return;
  }
  frame.timer.begin("geometry");
  drawInto(gl, state.gBuffer, frame, () => geometryPass(gl, state, frame));
  frame.timer.end();
  frame.timer.begin("occlusion");
  drawInto(gl, state.rawOcclusion, frame, () => occlusionPass(gl, state, frame));
  frame.timer.end();
  if (params.blur !== "off") {
    frame.timer.begin("blur");
    drawInto(gl, state.blurredOcclusion, frame, () => blurPass(gl, state, frame));
    frame.timer.end();
  }
  const accessibility = params.blur === "off" ? state.rawOcclusion : state.blurredOcclusion;
  frame.timer.begin(params.view === "final" ? "lighting" : "buffer-view");
  if (params.view === "final") lightingPass(gl, state, frame, accessibility.color);
  else showBuffer(gl, state, frame, params.view === "ao-raw" ? state.rawOcclusion : accessibility);
  frame.timer.end();
}
// #endregion

// #region geometryPass
// 1. Normal and depth per pixel: ssao-geometry.frag writes the eye-space normal to
// COLOR_ATTACHMENT0 (RGBA16F) and the depth −z to COLOR_ATTACHMENT1 (R32F); the
// depth test needs the FBO's own depth attachment too.
function geometryPass(gl, state, frame) {
  gl.clearColor(0, 0, 0, 0); // both attachments; depth 0: no surface
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
  gl.enable(gl.DEPTH_TEST);
  state.geometry.use(frame, state.light);
  drawObjects(state.geometry, state.objects);
}
// #endregion

// #region occlusionPass
// 2. One full-screen triangle: ssao.frag samples `samples` neighbours per pixel.
function occlusionPass(gl, state, frame) {
  const { params } = frame;
  const { occlusion: program } = state;
  const u = program.uniforms;
  gl.disable(gl.DEPTH_TEST);
  gl.useProgram(program.program);
  setPositionUniforms(gl, program, state, frame);
  bindTexture(gl, 2, state.noise, u.rotationNoise);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.REPEAT);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.REPEAT);
  gl.uniform2fv(u.kernel, kernelFor(state, params.samples));
  gl.uniform1i(u.samples, params.samples);
  gl.uniform1f(u.radius, params.radius);
  gl.uniform1f(u.strength, params.strength);
  gl.uniform1i(u.noise, params.noise === "on" ? 1 : 0);
  gl.drawArrays(gl.TRIANGLES, 0, 3);
}
// #endregion

// #region blurPass
// 3. The occlusion smoothed over 4×4 pixels (bilateral: not across depth edges).
function blurPass(gl, state, frame) {
  const { blur: program } = state;
  const u = program.uniforms;
  gl.useProgram(program.program);
  setPositionUniforms(gl, program, state, frame);
  bindTexture(gl, 2, state.rawOcclusion.color, u.rawOcclusion);
  gl.uniform1i(u.bilateral, frame.params.blur === "bilateral" ? 1 : 0);
  gl.drawArrays(gl.TRIANGLES, 0, 3);
}
// #endregion

// #region lightingPass
// 4. The scene again with Phong, its ambient term times the pixel's accessibility.
function lightingPass(gl, state, frame, accessibility) {
  const { lit } = state;
  clearView(gl, state);
  gl.enable(gl.DEPTH_TEST);
  lit.use(frame, state.light);
  bindTexture(gl, 1, accessibility, lit.uniforms.occlusion);
  gl.uniform4fv(lit.uniforms.viewport, frame.viewport);
  drawObjects(lit, state.objects);
  gl.bindTexture(gl.TEXTURE_2D, null);
  gl.activeTexture(gl.TEXTURE0);
}
// #endregion

function clearView(gl, state) {
  gl.clearColor(...state.scene.background, 1.0);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT | gl.STENCIL_BUFFER_BIT);
}

// The views of the intermediate buffers, and of the ray-traced reference.
function showBuffer(gl, state, frame, accessibility) {
  const { params } = frame;
  const { bufferView: program, reference } = state;
  const u = program.uniforms;
  const wantsReference = showsReference(params);
  // This view's camera and size, and the occlusion radius.
  if (wantsReference) requestReference(gl, reference, referenceUrl(REFERENCE_ROUTE, frame, { radius: params.radius }), state.redraw);
  const ready = reference.status === "done";
  // Until the reference arrives, these views show the SSAO buffer (the status says so).
  const mode = wantsReference && !ready ? VIEW_MODES["ao-blurred"] : VIEW_MODES[params.view];
  clearView(gl, state);
  gl.disable(gl.DEPTH_TEST);
  gl.useProgram(program.program);
  bindTexture(gl, 0, state.gBuffer.colors[0], u.normals);
  bindTexture(gl, 1, state.gBuffer.colors[1], u.eyeDepth);
  bindTexture(gl, 2, accessibility.color, u.occlusion);
  bindTexture(gl, 3, reference.texture, u.reference);
  gl.uniform1i(u.mode, mode);
  gl.uniform4fv(u.viewport, frame.viewport);
  gl.uniform2f(u.depthRange, 0.5 * params.distance, 1.5 * params.distance);
  gl.uniform1f(u.maxError, MAX_ERROR_SHOWN);
  gl.uniform3fv(u.background, state.scene.background);
  gl.drawArrays(gl.TRIANGLES, 0, 3);
  gl.bindTexture(gl.TEXTURE_2D, null);
  gl.activeTexture(gl.TEXTURE0);
  gl.enable(gl.DEPTH_TEST);
  if (params.view === "error" && ready) {
    reference.stats = compareWithReference(gl, accessibility, state.gBuffer, reference.pixels);
    frame.bindOutput(); // the comparison read from SSAO's FBOs
  }
}

const showsReference = (params) => params.view === "ground-truth" || params.view === "error";

// One plain pass of the same scene: the course's Phong with a constant ambient.
export function drawPlain(gl, state, frame) {
  clearView(gl, state);
  gl.enable(gl.DEPTH_TEST);
  state.phong.use(frame, state.light);
  drawObjects(state.phong, state.objects);
}

// compare=1: without and with ambient occlusion, side by side.
export function views(params) {
  if (!params.compare) return [{ params: {} }];
  return ["no-ao", "final"].map((view) => ({ params: { view }, label: `ssao.compare.${view}` }));
}

export function info(state, frame) {
  const { params } = frame;
  return {
    light: { ...state.light },
    background: state.scene.background,
    scene: state.scene,
    objects: state.objects.map((object) => objectInfo(object)),
    kernel: sampleKernel(params.samples),
    rotationAngles: rotationAngles(),
    buffers: { normals: "RGBA16F", eyeDepth: "R32F", depthTest: "DEPTH24_STENCIL8", occlusion: "R8", blurred: "R8" },
    // The views that show the reference say how it stands (the others use none).
    reference: showsReference(params) ? referenceInfo(state.reference) : null,
  };
}

// The live values of the occlusion formula.
export function formulaValues(params) {
  return { samples: String(params.samples), radius: params.radius.toFixed(2), strength: params.strength.toFixed(2) };
}

// Under the canvas: the reference's progress and, in view=error, how SSAO compares.
export function status(params, info, t) {
  const { reference } = info;
  if (!reference) return null;
  // The statistics exist only for a reference that is there (a new one clears them).
  if (params.view === "error" && reference.meanError !== undefined) return statisticsStatus(reference, t);
  return referenceStatus(reference, t, REFERENCE_MESSAGES);
}

// What each stage of the pipeline diagram does in the occlusion pass.
export function pipeline(params, t) {
  return {
    vertex: { lines: [t("ssao.diagram.fullscreen")], wrong: false },
    raster: { lines: [t("ssao.diagram.pixels")], wrong: false },
    fragment: {
      lines: ["max(0, n·v) · 1/(1 + d)", t("ssao.diagram.samples", { samples: params.samples, noise: t(`choice.noise.${params.noise}`) })],
      wrong: params.noise !== "on",
    },
    framebuffer: { lines: [t("ssao.diagram.buffers"), t(`choice.blur.${params.blur}`)], wrong: params.blur !== "bilateral" },
  };
}
