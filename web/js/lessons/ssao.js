// Lección: Ambient occlusion. Screen-space ambient occlusion in the lecture's four
// steps: (1) the scene's normal and depth per pixel into an FBO, (2) each pixel's
// occlusion from neighbours sampled at random, max(0, dot(n, v)) · 1/(1 + d), into
// an FBO of its own, (3) that occlusion smoothed into another FBO, (4) Phong whose
// constant ambient term is attenuated by it. The scene (web/scenes/ssao.json) is
// also read by the server, which ray-traces the reference the SSAO is compared with.
import { mat4 } from "gl-matrix";
import { DemoError } from "../core/errors.js";
import { createFramebuffer, deleteFramebuffer } from "../core/framebuffer.js";
import { createMesh, deleteMesh, drawSolid, exampleCube, examplePlane, exampleSphere } from "../core/geometry.js";
import { loadPhong } from "../core/phong.js";
import { allPrograms, fetchText, loadProgram } from "../core/program.js";
import { objectInfo } from "../core/sceneInfo.js";

export const SCENE_URL = "/static/scenes/ssao.json";
export const REFERENCE_URL = "/api/ssao/reference";
// The server ray-traces at most this many pixels on the longest side (ssao-view.frag
// stretches it over the view): the default view's reference stays under 30 s.
export const REFERENCE_MAX_SIDE = 384;
const REFERENCE_POLL_MS = 400;

const NOISE_SIZE = 4; // the rotation texture's side, and the blur's block
const KERNEL_SEED = 1221;
const NOISE_SEED = 7;
const MAX_ERROR_SHOWN = 0.5; // |SSAO − reference| shown white in view=error

const VIEW_MODES = { normals: 0, depth: 1, "ao-raw": 2, "ao-blurred": 2, "ground-truth": 3, error: 4 };

// Seeded random numbers in [0, 1) (mulberry32): the same kernel and noise everywhere.
export function random(seed) {
  let state = seed >>> 0;
  return () => {
    state = (state + 0x6d2b79f5) >>> 0;
    let x = Math.imul(state ^ (state >>> 15), 1 | state);
    x ^= x + Math.imul(x ^ (x >>> 7), 61 | x);
    return ((x ^ (x >>> 14)) >>> 0) / 4294967296;
  };
}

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

// NOISE_SIZE² random rotations, tiled over the screen: neighbouring pixels use
// differently rotated kernels, which turns banding into noise the blur removes.
export function rotationAngles(seed = NOISE_SEED) {
  const next = random(seed);
  return Array.from({ length: NOISE_SIZE * NOISE_SIZE }, () => 2 * Math.PI * next());
}
// #endregion

// The scene file's placement: model = T · Rx · Ry · Rz · S (degrees).
export function placement({ translate, rotate, scale }) {
  const model = mat4.fromTranslation(mat4.create(), translate);
  mat4.rotateX(model, model, (rotate[0] * Math.PI) / 180);
  mat4.rotateY(model, model, (rotate[1] * Math.PI) / 180);
  mat4.rotateZ(model, model, (rotate[2] * Math.PI) / 180);
  return mat4.scale(model, model, scale);
}

function materialOf({ ambient, diffuse, specular, shininess }) {
  return { ambient, diffuse, specular, shininess, alpha: 1 };
}

function createNoiseTexture(gl) {
  const bytes = new Uint8Array(rotationAngles().flatMap((angle) => [
    Math.round((Math.cos(angle) * 0.5 + 0.5) * 255), Math.round((Math.sin(angle) * 0.5 + 0.5) * 255), 0, 255,
  ]));
  const texture = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, texture);
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, NOISE_SIZE, NOISE_SIZE, 0, gl.RGBA, gl.UNSIGNED_BYTE, bytes);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
  gl.bindTexture(gl.TEXTURE_2D, null);
  return texture;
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
  const reference = { url: null, status: "idle", progress: 0, texture: gl.createTexture(), pixels: null, stats: null };
  gl.bindTexture(gl.TEXTURE_2D, reference.texture);
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, 1, 1, 0, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
  gl.bindTexture(gl.TEXTURE_2D, null);
  return {
    scene, light: scene.light, objects, meshes, phong, geometry, lit, occlusion, blur, bufferView, reference, redraw,
    noise: createNoiseTexture(gl),
    gBuffer: createFramebuffer(gl, { colors: ["RGBA16F", "R32F"] }), // normal, depth
    rawOcclusion: occlusionBuffer(gl),
    blurredOcclusion: occlusionBuffer(gl),
    kernels: new Map(),
  };
}

// Frees what init made (demo.reload() calls it on the state it replaces). A poll
// for the reference still in flight checks reference.url after every wait: with
// none it stops, and never uploads into the deleted texture.
export function dispose(gl, state) {
  const { phong, geometry, lit, occlusion, blur, bufferView, meshes, reference } = state;
  [phong, geometry, lit, occlusion, blur, bufferView].forEach(({ program }) => gl.deleteProgram(program));
  Object.values(meshes).forEach((mesh) => deleteMesh(gl, mesh));
  reference.url = null;
  gl.deleteTexture(reference.texture);
  gl.deleteTexture(state.noise);
  [state.gBuffer, state.rawOcclusion, state.blurredOcclusion].forEach((target) => deleteFramebuffer(gl, target));
}

// An R8 occlusion buffer. The canvas reads it with LINEAR filtering: bilinear
// upsampling when it is half the size; passes 2 and 3 read texel centres, exact.
const occlusionBuffer = (gl) => createFramebuffer(gl, { colors: ["R8"], depth: false, filter: "LINEAR" });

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

// Into one of SSAO's FBOs, which cover this view only (demo.js scissors to it).
function bindTarget(gl, target, frame) {
  target.resize(...aoSize(frame));
  gl.bindFramebuffer(gl.FRAMEBUFFER, target.framebuffer);
  gl.disable(gl.SCISSOR_TEST);
  gl.viewport(0, 0, target.width, target.height);
}

// Back to where demo.js wants the view's image (the canvas, or a buffer view's FBO).
function bindView(gl, frame) {
  gl.bindFramebuffer(gl.FRAMEBUFFER, frame.target);
  gl.enable(gl.SCISSOR_TEST);
  gl.viewport(...frame.viewport);
  gl.scissor(...frame.viewport);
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
    drawPlain(gl, state, frame); // the course's Phong: a constant ambient
    return;
  }
  geometryPass(gl, state, frame);
  occlusionPass(gl, state, frame);
  const accessibility = params.blur === "off" ? state.rawOcclusion : blurPass(gl, state, frame);
  bindView(gl, frame);
  if (params.view === "final") lightingPass(gl, state, frame, accessibility.color);
  else showBuffer(gl, state, frame, params.view === "ao-raw" ? state.rawOcclusion : accessibility);
}
// #endregion

// #region geometryPass
// 1. Normal and depth per pixel: ssao-geometry.frag writes the eye-space normal to
// COLOR_ATTACHMENT0 (RGBA16F) and the depth −z to COLOR_ATTACHMENT1 (R32F); the
// depth test needs the FBO's own depth attachment too.
function geometryPass(gl, state, frame) {
  bindTarget(gl, state.gBuffer, frame);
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
  bindTarget(gl, state.rawOcclusion, frame);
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
  bindTarget(gl, state.blurredOcclusion, frame);
  gl.useProgram(program.program);
  setPositionUniforms(gl, program, state, frame);
  bindTexture(gl, 2, state.rawOcclusion.color, u.rawOcclusion);
  gl.uniform1i(u.bilateral, frame.params.blur === "bilateral" ? 1 : 0);
  gl.drawArrays(gl.TRIANGLES, 0, 3);
  return state.blurredOcclusion;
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
  if (wantsReference) requestReference(state, frame);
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
    reference.stats = compareWithReference(gl, accessibility, state.gBuffer, reference);
    bindView(gl, frame);
  }
}

const showsReference = (params) => params.view === "ground-truth" || params.view === "error";

// The reference for this view's camera: the server ray-traces it (at most
// REFERENCE_MAX_SIDE pixels a side) and caches it; we poll until it is there.
export function referenceRequest(frame) {
  const [, , width, height] = frame.viewport;
  const scale = Math.min(1, REFERENCE_MAX_SIDE / Math.max(width, height));
  const numbers = (matrix) => Array.from(matrix, (value) => Number(value.toFixed(6))).join(",");
  const query = new URLSearchParams({
    view: numbers(frame.view), projection: numbers(frame.projection),
    width: String(Math.max(16, Math.round(width * scale))), height: String(Math.max(16, Math.round(height * scale))),
    radius: String(frame.params.radius),
  });
  return `${REFERENCE_URL}?${query}`;
}

function requestReference(state, frame) {
  const url = referenceRequest(frame);
  const { reference } = state;
  if (reference.url === url) return;
  Object.assign(reference, { url, status: "queued", progress: 0, pixels: null, stats: null, detail: "", retryAfter: 0 });
  pollReference(state, url).catch((error) => {
    if (reference.url !== url) return;
    Object.assign(reference, { status: "failed", detail: String(error.message ?? error) });
    state.redraw();
  });
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

async function pollReference(state, url) {
  const { reference } = state;
  for (;;) {
    const response = await fetch(url);
    const body = await response.json().catch(() => ({ detail: `HTTP ${response.status}` }));
    if (reference.url !== url) return; // the camera or radius changed meanwhile
    // 503 with Retry-After: too many references pending on the server. Not a failure:
    // ask again when it says (Number(null) is 0, so a 503 without the header fails).
    const retryAfter = response.status === 503 ? Number(response.headers.get("Retry-After")) : 0;
    if (retryAfter > 0) {
      Object.assign(reference, { status: "busy", progress: 0, retryAfter });
      state.redraw();
      await sleep(1000 * retryAfter);
      continue;
    }
    if (!response.ok) throw new Error(body.detail ?? response.status);
    if (body.status === "failed") {
      Object.assign(reference, { status: "failed", detail: body.detail ?? "" });
      break;
    }
    if (body.status === "done") { // "done" here only once the image is on the GPU
      const image = await fetch(body.image).then((answer) => answer.blob());
      const bitmap = await createImageBitmap(image, { premultiplyAlpha: "none", colorSpaceConversion: "none" });
      if (reference.url !== url) return;
      uploadReference(state, bitmap, body.seconds);
      break;
    }
    Object.assign(reference, { status: body.status, progress: body.progress ?? 0 });
    state.redraw(); // the progress shows under the canvas
    await sleep(REFERENCE_POLL_MS);
  }
  state.redraw();
}

function uploadReference(state, bitmap, seconds) {
  const { reference } = state;
  const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
  const context = canvas.getContext("2d");
  context.drawImage(bitmap, 0, 0);
  const pixels = context.getImageData(0, 0, bitmap.width, bitmap.height);
  const { gl } = state.objects[0].mesh;
  gl.bindTexture(gl.TEXTURE_2D, reference.texture);
  gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, true); // PNG rows go top to bottom, GL's bottom to top
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
  gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
  gl.bindTexture(gl.TEXTURE_2D, null);
  Object.assign(reference, { status: "done", progress: 1, pixels, seconds });
}

// Mean |SSAO − reference| and their correlation over the pixels where both see a
// surface, each reference pixel against the SSAO pixel it covers.
function compareWithReference(gl, accessibility, gBuffer, { pixels }) {
  const { width, height } = accessibility;
  const ssao = new Uint8Array(width * height * 4);
  gl.bindFramebuffer(gl.FRAMEBUFFER, accessibility.framebuffer);
  gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, ssao);
  const depth = new Float32Array(width * height * 4);
  gl.bindFramebuffer(gl.FRAMEBUFFER, gBuffer.framebuffer);
  gl.readBuffer(gl.COLOR_ATTACHMENT1);
  gl.readPixels(0, 0, width, height, gl.RGBA, gl.FLOAT, depth);
  gl.readBuffer(gl.COLOR_ATTACHMENT0);
  const pairs = [];
  for (let row = 0; row < pixels.height; row++) {
    const y = height - 1 - Math.floor(((row + 0.5) * height) / pixels.height); // readPixels rows go bottom to top
    for (let column = 0; column < pixels.width; column++) {
      const at = 4 * (row * pixels.width + column);
      if (pixels.data[at + 3] < 128) continue;
      const x = Math.floor(((column + 0.5) * width) / pixels.width);
      if (depth[4 * (y * width + x)] === 0) continue; // SSAO sees background there
      pairs.push([ssao[4 * (y * width + x)] / 255, pixels.data[at] / 255]);
    }
  }
  return correlate(pairs);
}

export function correlate(pairs) {
  const n = pairs.length;
  const mean = (f) => pairs.reduce((sum, pair) => sum + f(pair), 0) / n;
  const [ma, mb] = [mean(([a]) => a), mean(([, b]) => b)];
  const covariance = mean(([a, b]) => (a - ma) * (b - mb));
  const deviation = Math.sqrt(mean(([a]) => (a - ma) ** 2) * mean(([, b]) => (b - mb) ** 2));
  return { pixels: n, meanError: mean(([a, b]) => Math.abs(a - b)), correlation: deviation > 0 ? covariance / deviation : 0 };
}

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
  const { url, status, progress, stats, detail, pixels, seconds, retryAfter } = state.reference;
  return {
    light: { ...state.light },
    background: state.scene.background,
    scene: state.scene,
    objects: state.objects.map((object) => objectInfo(object)),
    kernel: sampleKernel(params.samples),
    rotationAngles: rotationAngles(),
    buffers: { normals: "RGBA16F", eyeDepth: "R32F", depthTest: "DEPTH24_STENCIL8", occlusion: "R8", blurred: "R8" },
    // The views that show the reference say how it stands (the others use none).
    reference: showsReference(params)
      ? { url, status, progress, detail, seconds, retryAfter, size: pixels ? [pixels.width, pixels.height] : null, ...(stats ?? {}) }
      : null,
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
  if (reference.status === "failed") return { text: t("ssao.status.failed", { detail: reference.detail }) };
  if (reference.status === "busy") return { text: t("ssao.status.busy", { seconds: reference.retryAfter }) };
  if (reference.status !== "done") {
    return { text: t("ssao.status.computing", { percent: Math.round(100 * reference.progress) }), progress: reference.progress };
  }
  if (params.view === "error" && reference.meanError !== undefined) {
    return { text: t("ssao.status.error", {
      mean: reference.meanError.toFixed(3), correlation: reference.correlation.toFixed(3), pixels: reference.pixels,
    }) };
  }
  return { text: t("ssao.status.done", { seconds: (reference.seconds ?? 0).toFixed(1), width: reference.size[0], height: reference.size[1] }) };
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
