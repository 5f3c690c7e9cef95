// Lección: Transparencia. Opaque objects first, then the transparent ones sorted
// back to front, blended with the over operator and without depth writes; closed
// objects drawn twice (Listado 1 of the lecture). Every mistake is a parameter.
// Beyond the lecture, `oit` composites the glass without sorting it: depth peeling
// (exact with enough layers) or weighted blended OIT (McGuire and Bavoil 2013, an
// approximation in one geometry pass).
import { mat4, vec3 } from "gl-matrix";
import { DemoError } from "../core/errors.js";
import { createFramebuffer, deleteFramebuffer, withTarget } from "../core/framebuffer.js";
import { createMesh, deleteMesh, drawSolid, exampleCube, examplePlane } from "../core/geometry.js";
import { loadPhong, loadPhongOnDemand } from "../core/phong.js";
import { allPrograms, loadProgramOnDemand } from "../core/program.js";
import { BACKGROUND, matte, placed } from "../core/scene.js";
import { objectInfo } from "../core/sceneInfo.js";

export const LIGHT = {
  position: [3.0, 6.0, 4.0],
  ambient: [0.25, 0.25, 0.25],
  diffuse: [0.85, 0.85, 0.85],
  specular: [0.9, 0.9, 0.9],
};

// The cubes carry the lecture's example, alpha 0.3, 0.5 and 0.7; the crossing panes 0.5.
export const DEFAULT_ALPHA = { red: 0.3, green: 0.5, blue: 0.7, cyan: 0.5, yellow: 0.5 };

const glass = (r, g, b) => ({ ...matte(r, g, b), specular: [0.8, 0.8, 0.8], shininess: 48 });

// Transparent objects are listed in an order that is neither back to front nor
// front to back from the default camera, so sort=none shows its own mistake.
function buildScene(cube, plane) {
  return [
    { name: "floor", mesh: plane, model: placed([0, 0, 0], [9, 1, 9]),
      material: { ...matte(0.85, 0.85, 0.8), checkerTint: [0.3, 0.3, 0.32], checkerSize: 1 } },
    { name: "column", mesh: cube, model: placed([-1.2, 1.1, -1.8], [0.7, 2.2, 0.7]), material: matte(0.95, 0.55, 0.15) },
    { name: "block", mesh: cube, model: placed([0.9, 0.4, -1.6], [1.8, 0.8, 0.7]), material: matte(0.9, 0.9, 0.9) },
    { name: "green", mesh: cube, model: placed([-0.5, 0.62, 0.2], [1.2, 1.2, 1.2]), material: glass(0.2, 0.85, 0.3), transparent: true },
    { name: "blue", mesh: cube, model: placed([0.4, 0.62, 1.5], [1.2, 1.2, 1.2]), material: glass(0.2, 0.4, 0.95), transparent: true },
    { name: "red", mesh: cube, model: placed([-1.8, 0.62, -1.1], [1.2, 1.2, 1.2]), material: glass(0.95, 0.2, 0.2), transparent: true },
    { name: "yellow", mesh: cube, model: placed([2.6, 0.8, 0.4], [1.8, 1.4, 0.05], { yawDegrees: -35 }), material: glass(0.95, 0.85, 0.1), transparent: true },
    { name: "cyan", mesh: cube, model: placed([2.4, 0.8, 0.2], [1.8, 1.4, 0.05], { yawDegrees: 40 }), material: glass(0.1, 0.85, 0.9), transparent: true },
  ];
}

// view=oit-error: the exact answer is depth peeling with this many layers (no pixel
// of the scene has more glass fragments from any camera the panel allows), and
// this difference shows white.
export const EXACT_PEELS = 8;
export const MAX_ERROR_SHOWN = 0.25;

export async function init(gl, { redraw }) {
  const vertex = "/static/shaders/phong.vert";
  const fullScreen = "/static/shaders/fullscreen.vert";
  // The lecture's program now; the OIT ones when first used (.get()).
  const [phong, peel, accumulate, revealage, texture, underOpaque, resolve, error] = await allPrograms(gl, [
    loadPhong(gl),
    loadPhongOnDemand(gl, vertex, "/static/shaders/oit-peel.frag"),
    loadPhongOnDemand(gl, vertex, "/static/shaders/oit-accumulate.frag"),
    loadPhongOnDemand(gl, vertex, "/static/shaders/oit-revealage.frag"),
    loadProgramOnDemand(gl, fullScreen, "/static/shaders/oit-texture.frag"),
    loadProgramOnDemand(gl, fullScreen, "/static/shaders/oit-under-opaque.frag"),
    loadProgramOnDemand(gl, fullScreen, "/static/shaders/oit-resolve.frag"),
    loadProgramOnDemand(gl, fullScreen, "/static/shaders/oit-error.frag"),
  ]);
  const cube = createMesh(gl, exampleCube);
  const plane = createMesh(gl, examplePlane);
  const colourAndDepth = { colors: [{ format: "RGBA8" }], depth: { format: "DEPTH_COMPONENT32F" } };
  const opaque = createFramebuffer(gl, colourAndDepth);
  const weighted = createFramebuffer(gl, { colors: [{ format: "RGBA16F" }, { format: "R8" }], depth: null });
  // Weighted blended tests the glass against the opaque scene with the depth test: the
  // opaque scene's depth texture is its FBO's depth attachment too, attached once (the
  // texture keeps its name when resize() gives it new pixels).
  gl.bindFramebuffer(gl.FRAMEBUFFER, weighted.framebuffer);
  gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.TEXTURE_2D, opaque.depth, 0);
  gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  return {
    phong, peel, accumulate, revealage, texture, underOpaque, resolve, error,
    objects: buildScene(cube, plane), meshes: [cube, plane], redraw,
    // One occlusion query per peel: did it find any glass? (the layers a pixel needs)
    layerQueries: Array.from({ length: EXACT_PEELS }, () => gl.createQuery()),
    layers: null, // the last answer: { peeled, withGlass }
    watching: false,
    disposed: false,
    // Weighted blended OIT renders into RGBA16F, which WebGL 2 allows only with this extension.
    floatTargets: Boolean(gl.getExtension("EXT_color_buffer_float")),
    // One blendFunc per draw buffer (WebGL 2 alone has one for all): weighted blended
    // draws the glass once into both its targets; without it, once into each.
    drawBuffersIndexed: gl.getExtension("OES_draw_buffers_indexed"),
    targets: {
      opaque,
      peels: [createFramebuffer(gl, colourAndDepth), createFramebuffer(gl, colourAndDepth)], // ping-pong
      under: createFramebuffer(gl, { colors: [{ format: "RGBA8" }], depth: null }),
      weighted,
      exactImage: createFramebuffer(gl),
      weightedImage: createFramebuffer(gl),
    },
  };
}

// Frees what init made (demo.reload() calls it on the state it replaces).
export function dispose(gl, state) {
  const { phong, peel, accumulate, revealage, texture, underOpaque, resolve, error } = state;
  gl.deleteProgram(phong.program);
  [peel, accumulate, revealage, texture, underOpaque, resolve, error].forEach((onDemand) => onDemand.delete());
  state.meshes.forEach((mesh) => deleteMesh(gl, mesh));
  state.layerQueries.forEach((query) => gl.deleteQuery(query));
  state.disposed = true; // a query watch still scheduled stops
  const { peels, ...single } = state.targets;
  [...peels, ...Object.values(single)].forEach((target) => deleteFramebuffer(gl, target));
}

// The selected object takes the alpha parameter; the others keep the lecture's.
function materialOf(object, params) {
  if (!object.transparent) return object.material;
  const alpha = object.name === params.selected ? params.alpha : DEFAULT_ALPHA[object.name];
  return { ...object.material, alpha };
}

// #region sortTransparent
// Depth of the object's centre in view space (−z grows away from the camera).
function viewDepth(view, object) {
  const center = vec3.transformMat4(vec3.create(), [0, 0, 0], mat4.multiply(mat4.create(), view, object.model));
  return -center[2];
}

function sortTransparent(objects, view, mode) {
  if (mode === "none") return objects;
  const backToFront = [...objects].sort((a, b) => viewDepth(view, b) - viewDepth(view, a));
  return mode === "back-to-front" ? backToFront : backToFront.reverse();
}
// #endregion

// #region drawScene
export function draw(gl, state, frame) {
  const { params } = frame;
  if (params.view === "oit-error") return drawOitError(gl, state, frame);
  if (params.oit === "depth-peeling") return drawPeeled(gl, state, frame);
  if (params.oit === "weighted-blended") return drawWeighted(gl, state, frame);
  const { phong, objects } = state;
  gl.clearColor(...BACKGROUND, 1.0);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
  gl.enable(gl.DEPTH_TEST);
  phong.use(frame, LIGHT);

  const opaque = objects.filter((object) => !object.transparent);
  const glass = objects.filter((object) => object.transparent);
  const transparent = sortTransparent(glass, frame.view, params.sort);

  if (params.order === "opaque-first") {
    frame.timer.begin("opaque");
    drawOpaque(phong, opaque);
    frame.timer.end();
    frame.timer.begin("transparent");
    drawTransparent(gl, phong, transparent, params);
    frame.timer.end();
  } else {
    // Mistake: the opaque objects drawn afterwards cover the glass.
    frame.timer.begin("transparent");
    drawTransparent(gl, phong, transparent, params);
    frame.timer.end();
    frame.timer.begin("opaque");
    drawOpaque(phong, opaque);
    frame.timer.end();
  }
}
// #endregion

function drawOpaque(phong, objects) {
  for (const object of objects) {
    phong.setObject(object.model, object.material);
    drawSolid(object.mesh);
  }
}

// #region drawTransparent
function drawTransparent(gl, phong, objects, params) {
  if (params.blend === "swapped") {
    gl.blendFunc(gl.ONE_MINUS_SRC_ALPHA, gl.SRC_ALPHA); // mistake: swapped
  } else if (params.alphaMode === "premultiplied") {
    // The factors for premultiplied alpha: the source's colour is taken as it comes
    // (ONE), as if the shader had already multiplied it by alpha. This lesson's shader
    // writes it straight, so the glass adds its colour instead of mixing it.
    gl.blendFunc(gl.ONE, gl.ONE_MINUS_SRC_ALPHA);
  } else {
    gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA); // over operator
  }
  gl.enable(gl.BLEND);
  // Correct: false. Depth is still tested (opaque objects hide the glass)
  // but not written.
  gl.depthMask(params.depthWrite === "on");

  for (const object of objects) {
    phong.setObject(object.model, materialOf(object, params));
    if (params.faces === "two-pass") {
      gl.enable(gl.CULL_FACE);
      gl.cullFace(gl.FRONT); // first the far side of the object...
      drawSolid(object.mesh);
      gl.cullFace(gl.BACK); // ...then the near side, blended over it
      drawSolid(object.mesh);
    } else if (params.faces === "cull-back") {
      gl.enable(gl.CULL_FACE);
      gl.cullFace(gl.BACK); // the far side is never drawn
      drawSolid(object.mesh);
    } else {
      gl.disable(gl.CULL_FACE); // faces blend in mesh order, not by depth
      drawSolid(object.mesh);
    }
  }

  gl.disable(gl.CULL_FACE);
  gl.disable(gl.BLEND);
  gl.depthMask(true);
}
// #endregion

// ---- Order-independent transparency (beyond the lecture) ----

// Both OIT methods start alike: the opaque scene as the lecture draws it, once, into
// an FBO of this view whose colour and depth are textures. The glass passes test
// against that depth (weighted blended with the depth test, as its FBO's depth
// attachment; depth peeling in the shader, its depth test busy peeling), and the last
// pass of each method puts the glass over that colour into the frame's output.
// #region drawOpaqueScene
function drawOpaqueScene(gl, state, frame) {
  const { phong, objects, targets } = state;
  targets.opaque.resize(...sizeOf(frame));
  frame.timer.begin("opaque");
  withTarget(gl, targets.opaque, frame, () => {
    gl.clearColor(...BACKGROUND, 1.0);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    phong.use(frame, LIGHT);
    drawOpaque(phong, objects.filter((object) => !object.transparent));
  });
  frame.timer.end();
}

// All the glass, with no culling: front and back faces are fragments like any other,
// and the methods below order them (peeling) or need no order (weighted blended).
function drawGlass(program, objects, params) {
  for (const object of objects.filter((candidate) => candidate.transparent)) {
    program.setObject(object.model, materialOf(object, params));
    drawSolid(object.mesh);
  }
}

function bindTexture(gl, unit, texture, location) {
  gl.activeTexture(gl.TEXTURE0 + unit);
  gl.bindTexture(gl.TEXTURE_2D, texture);
  gl.uniform1i(location, unit);
}

function unbindTextures(gl, units) {
  for (let unit = units - 1; unit >= 0; unit--) {
    gl.activeTexture(gl.TEXTURE0 + unit);
    gl.bindTexture(gl.TEXTURE_2D, null);
  }
}

// One full-screen triangle that outputs `texture` (premultiplied) through the
// blending stage with the factors given: the under operator into the layers'
// accumulation, or one layer over the background.
function compositeTexture(gl, state, texture, offset, source, destination) {
  const program = state.texture.get();
  gl.disable(gl.DEPTH_TEST);
  gl.enable(gl.BLEND);
  gl.blendFunc(source, destination);
  gl.useProgram(program.program);
  bindTexture(gl, 0, texture, program.uniforms.source);
  gl.uniform2fv(program.uniforms.offset, offset);
  gl.drawArrays(gl.TRIANGLES, 0, 3);
  unbindTextures(gl, 1);
  gl.disable(gl.BLEND);
  gl.enable(gl.DEPTH_TEST);
}
// #endregion

// The OIT targets cover one view; a full-screen pass into the frame's output reads
// them at gl_FragCoord − the view's corner.
const sizeOf = (frame) => frame.viewport.slice(2);
const offsetOf = (frame) => frame.viewport.slice(0, 2);

// #region drawPeeled
// Depth peeling (Everitt 2001): each peel draws all the glass and keeps, per pixel,
// the nearest fragment behind the previous peel's depth. Two depth textures take
// turns (ping-pong): one is written by this peel while the shader reads the other.
// Each layer goes UNDER the ones before (front to back), and the sum over the opaque scene.
function drawPeeled(gl, state, frame) {
  const { params } = frame;
  const { targets } = state;
  drawOpaqueScene(gl, state, frame);
  [...targets.peels, targets.under].forEach((target) => target.resize(...sizeOf(frame)));
  // Before the first peel, the "previous layer" is at depth 0: nothing is in front of it.
  withTarget(gl, targets.peels[1], frame, () => {
    gl.clearDepth(0.0);
    gl.clear(gl.DEPTH_BUFFER_BIT);
    gl.clearDepth(1.0);
  });
  withTarget(gl, targets.under, frame, () => {
    gl.clearColor(0, 0, 0, 0); // no glass yet: alpha_acc = 0
    gl.clear(gl.COLOR_BUFFER_BIT);
  });
  const shown = params.view === "peel-layer" ? Math.min(params.layer, params.peels) : params.peels;
  for (let i = 0; i < shown; i++) {
    const [current, previous] = [targets.peels[i % 2], targets.peels[(i + 1) % 2]];
    frame.timer.begin(`peel-${i + 1}`);
    gl.beginQuery(gl.ANY_SAMPLES_PASSED_CONSERVATIVE, state.layerQueries[i]);
    withTarget(gl, current, frame, () => peelLayer(gl, state, frame, previous));
    gl.endQuery(gl.ANY_SAMPLES_PASSED_CONSERVATIVE);
    frame.timer.end();
    if (params.view === "peel-layer") continue; // the layer is shown alone
    frame.timer.begin(`composite-${i + 1}`);
    // Under: C_acc += (1 − alpha_acc) · alpha · C, alpha_acc += (1 − alpha_acc) · alpha.
    withTarget(gl, targets.under, frame, () => compositeTexture(gl, state, current.color, [0, 0], gl.ONE_MINUS_DST_ALPHA, gl.ONE));
    frame.timer.end();
  }
  watchLayers(gl, state, shown);
  frame.timer.begin("resolve");
  if (params.view === "peel-layer") {
    // The layer alone, as glass over the background (and nothing in the depth buffer).
    gl.clearColor(...BACKGROUND, 1.0);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    compositeTexture(gl, state, targets.peels[(shown - 1) % 2].color, offsetOf(frame), gl.ONE, gl.ONE_MINUS_SRC_ALPHA);
  } else {
    // Premultiplied over, in the shader: C_final = C_acc + (1 − alpha_acc) · C_opaque.
    const underOpaque = state.underOpaque.get();
    gl.useProgram(underOpaque.program);
    bindTexture(gl, 0, targets.under.color, underOpaque.uniforms.layers);
    writeOpaqueScene(gl, state, frame, underOpaque);
  }
  frame.timer.end();
}

// The last pass of both methods: one full-screen triangle into the frame's output
// with the opaque scene's colour under the glass and its depth (gl_FragDepth) in the
// depth buffer, with no test (ALWAYS): the frame's buffers as if the opaque scene had
// been drawn there.
function writeOpaqueScene(gl, state, frame, program) {
  const { opaque } = state.targets;
  bindTexture(gl, 2, opaque.color, program.uniforms.opaqueColour);
  bindTexture(gl, 3, opaque.depth, program.uniforms.opaqueDepth);
  gl.uniform2fv(program.uniforms.offset, offsetOf(frame));
  gl.depthFunc(gl.ALWAYS);
  gl.drawArrays(gl.TRIANGLES, 0, 3);
  gl.depthFunc(gl.LESS);
  unbindTextures(gl, 4);
}

// The queries' answers arrive frames later (the GPU runs behind): read them once
// available, never waiting, and draw again if they changed what the page says.
function watchLayers(gl, state, peeled) {
  state.pending = peeled;
  if (state.watching) return;
  state.watching = true;
  const check = () => {
    if (state.disposed) return;
    const queries = state.layerQueries.slice(0, state.pending);
    if (!queries.every((query) => gl.getQueryParameter(query, gl.QUERY_RESULT_AVAILABLE))) {
      requestAnimationFrame(check);
      return;
    }
    state.watching = false;
    const withGlass = queries.filter((query) => gl.getQueryParameter(query, gl.QUERY_RESULT)).length;
    const changed = state.layers?.peeled !== state.pending || state.layers.withGlass !== withGlass;
    state.layers = { peeled: state.pending, withGlass };
    if (changed) state.redraw();
  };
  requestAnimationFrame(check);
}

function peelLayer(gl, state, frame, previous) {
  const { targets } = state;
  const peel = state.peel.get();
  gl.clearColor(0, 0, 0, 0); // alpha 0: no fragment in this layer
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
  gl.enable(gl.DEPTH_TEST); // LESS with depth writes: the nearest fragment left
  peel.use(frame, LIGHT);
  bindTexture(gl, 1, previous.depth, peel.uniforms.previousDepth);
  bindTexture(gl, 2, targets.opaque.depth, peel.uniforms.opaqueDepth);
  drawGlass(peel, state.objects, frame.params);
  unbindTextures(gl, 3);
}
// #endregion

// #region drawWeighted
// Weighted blended OIT (McGuire and Bavoil 2013): no order at all. Two sums over every
// glass fragment, which addition does not care about the order of, then one resolve.
// The glass goes once into both targets of one FBO (COLOR_ATTACHMENT0: RGBA16F
// accumulation, 1: R8 revealage), each with its own blendFunc: that takes
// OES_draw_buffers_indexed (WebGL 2 alone has one blendFunc for all draw buffers).
// Without it, the fallback draws the glass twice, once into each target.
function drawWeighted(gl, state, frame) {
  // RGBA16F colour attachments are renderable only with EXT_color_buffer_float:
  // without it, say so rather than draw something else.
  if (!state.floatTargets) throw new DemoError("error.extension", { name: "EXT_color_buffer_float" });
  const { targets, drawBuffersIndexed: indexed } = state;
  const accumulate = state.accumulate.get();
  drawOpaqueScene(gl, state, frame);
  targets.weighted.resize(...sizeOf(frame)); // its depth attachment: the opaque depth, just drawn
  frame.timer.begin("accumulate");
  withTarget(gl, targets.weighted, frame, () => {
    gl.clearBufferfv(gl.COLOR, 0, [0, 0, 0, 0]); // no glass: both sums 0
    gl.clearBufferfv(gl.COLOR, 1, [1, 1, 1, 1]); // nothing in front: all of the opaque scene shows
    gl.depthMask(false); // depthFunc(LESS): the glass behind an opaque object is hidden
    gl.enable(gl.BLEND);
    accumulate.use(frame, LIGHT);
    if (indexed) {
      indexed.blendFunciOES(0, gl.ONE, gl.ONE); // sum(alpha_i · C_i · w_i), sum(alpha_i · w_i)
      indexed.blendFunciOES(1, gl.ZERO, gl.ONE_MINUS_SRC_COLOR); // prod(1 − alpha_i)
      drawGlass(accumulate, state.objects, frame.params);
    } else {
      gl.drawBuffers([gl.COLOR_ATTACHMENT0, gl.NONE]); // the accumulation alone
      gl.blendFunc(gl.ONE, gl.ONE);
      drawGlass(accumulate, state.objects, frame.params);
      frame.timer.end();
      frame.timer.begin("revealage");
      gl.drawBuffers([gl.NONE, gl.COLOR_ATTACHMENT1]); // the revealage alone
      gl.blendFunc(gl.ZERO, gl.ONE_MINUS_SRC_COLOR);
      const revealage = state.revealage.get();
      revealage.use(frame, LIGHT);
      drawGlass(revealage, state.objects, frame.params);
      gl.drawBuffers([gl.COLOR_ATTACHMENT0, gl.COLOR_ATTACHMENT1]);
    }
    gl.disable(gl.BLEND);
    gl.depthMask(true);
  });
  frame.timer.end();
  frame.timer.begin("resolve");
  resolveWeighted(gl, state, frame);
  frame.timer.end();
}

// C_final = (1 − revealage) · average colour + revealage · C_opaque, in the shader.
function resolveWeighted(gl, state, frame) {
  const { targets } = state;
  const resolve = state.resolve.get();
  gl.useProgram(resolve.program);
  bindTexture(gl, 0, targets.weighted.colors[0], resolve.uniforms.accumulation);
  bindTexture(gl, 1, targets.weighted.colors[1], resolve.uniforms.revealage);
  writeOpaqueScene(gl, state, frame, resolve);
}
// #endregion

// #region drawOitError
// view=oit-error: weighted blended and the exact answer (depth peeling with
// EXACT_PEELS layers) each into an image of its own, then |difference| as heat.
function drawOitError(gl, state, frame) {
  const { targets } = state;
  const program = state.error.get();
  const [width, height] = sizeOf(frame);
  const into = (image, params) => ({
    ...frame,
    params: { ...frame.params, ...params },
    viewport: [0, 0, width, height],
    bindOutput: () => {
      gl.bindFramebuffer(gl.FRAMEBUFFER, image.framebuffer);
      gl.viewport(0, 0, width, height);
      gl.disable(gl.SCISSOR_TEST);
    },
  });
  targets.exactImage.resize(width, height);
  targets.weightedImage.resize(width, height);
  const exact = into(targets.exactImage, { oit: "depth-peeling", peels: EXACT_PEELS, view: "single" });
  exact.bindOutput();
  drawPeeled(gl, state, exact);
  const weighted = into(targets.weightedImage, { oit: "weighted-blended", view: "single" });
  weighted.bindOutput();
  drawWeighted(gl, state, weighted);
  frame.bindOutput();
  gl.disable(gl.DEPTH_TEST);
  gl.useProgram(program.program);
  bindTexture(gl, 0, targets.weightedImage.color, program.uniforms.approximate);
  bindTexture(gl, 1, targets.exactImage.color, program.uniforms.exact);
  gl.uniform2fv(program.uniforms.offset, offsetOf(frame));
  gl.uniform1f(program.uniforms.maxError, MAX_ERROR_SHOWN);
  gl.drawArrays(gl.TRIANGLES, 0, 3);
  unbindTextures(gl, 2);
  gl.enable(gl.DEPTH_TEST);
}
// #endregion

// One plain pass of the same scene: everything opaque, no blending, no culling.
export function drawPlain(gl, { phong, objects }, frame) {
  gl.clearColor(...BACKGROUND, 1.0);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
  gl.enable(gl.DEPTH_TEST);
  phong.use(frame, LIGHT);
  drawOpaque(phong, objects);
}

// compare-faces: the lecture's three face options; compare-oit: sorting (the lecture's
// path) beside the two OIT methods. peel-layer and oit-error need their own method.
export function views(params) {
  if (params.view === "compare-faces") {
    return ["none", "cull-back", "two-pass"].map((faces) => ({
      params: { faces, oit: "off" },
      label: `transparency.compare.${faces}`,
    }));
  }
  if (params.view === "compare-oit") {
    return ["off", "depth-peeling", "weighted-blended"].map((oit) => ({
      params: oit === "off" ? { oit, sort: "back-to-front" } : { oit },
      label: `transparency.compare-oit.${oit}`,
    }));
  }
  if (params.view === "peel-layer") return [{ params: { oit: "depth-peeling" } }];
  if (params.view === "oit-error") return [{ params: { oit: "weighted-blended" } }];
  return [{ params: {} }];
}

// Choosing another object in the panel brings its own alpha to the slider.
export const panelLinks = { selected: (name) => ({ alpha: DEFAULT_ALPHA[name] }) };

export function info({ objects, floatTargets, drawBuffersIndexed, layers }, frame) {
  const { params } = frame;
  const transparent = objects.filter((object) => object.transparent);
  return {
    light: { ...LIGHT },
    background: BACKGROUND,
    objects: objects.map((object) => objectInfo(object, materialOf(object, params))),
    drawOrder: sortTransparent(transparent, frame.view, params.sort).map((object) => object.name),
    oit: oitInfo(params, floatTargets, Boolean(drawBuffersIndexed), layers),
  };
}

// What the OIT method of this view does: the layers peeled (and the one shown) and
// how many of them found glass (the occlusion queries' answer, null until it arrives),
// or the weighted blended targets, weight and geometry passes (1 with
// OES_draw_buffers_indexed, 2 without); null on the lecture's path.
function oitInfo(params, floatTargets, indexed, layers) {
  const withGlass = (peeled) => (layers?.peeled === peeled ? layers.withGlass : null);
  if (params.view === "oit-error") {
    return {
      mode: "weighted-blended", exactPeels: EXACT_PEELS, maxErrorShown: MAX_ERROR_SHOWN, weight: "mcguire-bavoil-7", floatTargets,
      layersWithGlass: withGlass(EXACT_PEELS),
    };
  }
  if (params.oit === "depth-peeling") {
    const layerShown = params.view === "peel-layer" ? Math.min(params.layer, params.peels) : null;
    return {
      mode: "depth-peeling", peels: params.peels, layerShown, depthFormat: "DEPTH_COMPONENT32F", layerFormat: "RGBA8",
      layersWithGlass: withGlass(layerShown ?? params.peels),
    };
  }
  if (params.oit === "weighted-blended") {
    return {
      mode: "weighted-blended", weight: "mcguire-bavoil-7", accumulation: "RGBA16F", revealage: "R8", floatTargets,
      geometryPasses: indexed ? 1 : 2,
    };
  }
  return null;
}

// Under the canvas: the order in which the transparent objects are drawn, or what
// the OIT method does instead.
export function status(params, info, t) {
  const { oit } = info;
  if (oit?.mode === "depth-peeling" && oit.layerShown !== null) {
    return { text: t("transparency.status.peel-layer", { layer: oit.layerShown, peels: oit.peels }) };
  }
  if (oit?.mode === "depth-peeling") {
    const { peels, layersWithGlass: found } = oit;
    const layers = found === null ? "" : t(found < peels ? "transparency.status.layers-enough" : "transparency.status.layers-full", { found, peels });
    return { text: `${t("transparency.status.peeling", { peels })} ${layers}`.trim() };
  }
  if (params.view === "oit-error") return { text: t("transparency.status.oit-error", { peels: oit.exactPeels, max: oit.maxErrorShown }) };
  if (oit?.mode === "weighted-blended") {
    const passes = oit.geometryPasses === 1 ? t("transparency.status.weighted-one-pass") : t("transparency.status.weighted-two-passes");
    return { text: `${t("transparency.status.weighted")} ${passes}` };
  }
  return { text: `${t("status.draw-order")} ${info.drawOrder.map((name) => t(`object.${name}`)).join(" → ")}` };
}

export function formulaValues(params) {
  const alpha = params.alpha.toFixed(2);
  const rest = (1 - params.alpha).toFixed(2);
  const peels = String(params.peels);
  if (params.blend !== "over") return { alpha: rest, rest: alpha, peels };
  return params.alphaMode === "premultiplied" ? { alpha: "1.00", rest, peels } : { alpha, rest, peels };
}

// What each stage of the pipeline diagram does with the current parameters: GL
// calls as code, the rest in the student's language.
export function pipeline(params, t) {
  const oit = views(params)[0].params.oit ?? params.oit;
  if (oit === "off") return lecturePipeline(params, t);
  if (oit === "depth-peeling") {
    return {
      culling: { lines: ["disable(CULL_FACE)"], wrong: false },
      fragment: { lines: [t("diagram.oit.peel-discard"), t("diagram.oit.opaque-discard")], wrong: false },
      depth: { lines: ["depthFunc(LESS)", "depthMask(true)"], wrong: false },
      blending: { lines: ["ONE_MINUS_DST_ALPHA,", "ONE (under)"], wrong: false },
      framebuffer: { lines: [t("diagram.oit.peels", { peels: params.peels }), "gl_FragDepth = opaque"], wrong: false },
    };
  }
  return {
    culling: { lines: ["disable(CULL_FACE)"], wrong: false },
    fragment: { lines: [t("diagram.oit.weight")], wrong: false },
    depth: { lines: ["depthFunc(LESS)", "depthMask(false)"], wrong: false },
    blending: { lines: ["ONE, ONE;", "ZERO, ONE_MINUS_SRC_COLOR"], wrong: false },
    framebuffer: { lines: ["RGBA16F + R8", "gl_FragDepth = opaque"], wrong: false },
  };
}

function lecturePipeline(params, t) {
  const culling = {
    none: { lines: ["disable(CULL_FACE)"], wrong: true },
    "cull-back": { lines: ["cullFace(BACK)"], wrong: true },
    "two-pass": { lines: ["cullFace(FRONT),", "cullFace(BACK)"], wrong: false },
  }[params.faces];
  return {
    culling,
    depth: {
      lines: ["depthFunc(LESS)", `depthMask(${params.depthWrite === "on"})`],
      wrong: params.depthWrite === "on",
    },
    blending: {
      lines: {
        swapped: ["ONE_MINUS_SRC_ALPHA,", "SRC_ALPHA"],
        premultiplied: ["ONE,", "ONE_MINUS_SRC_ALPHA"],
        straight: ["SRC_ALPHA,", "ONE_MINUS_SRC_ALPHA"],
      }[params.blend === "swapped" ? "swapped" : params.alphaMode],
      wrong: params.blend !== "over" || params.alphaMode !== "straight",
    },
    framebuffer: {
      lines: [t(`diagram.order.${params.order}`), t(`diagram.sort.${params.sort}`)],
      wrong: params.order !== "opaque-first" || params.sort !== "back-to-front",
    },
  };
}
