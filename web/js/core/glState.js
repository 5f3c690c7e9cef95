// The GL state every frame starts from and leaves behind (the baseline): WebGL's
// initial state, save the depth test, which is on (the course's scenes are 3D; a
// lesson that turns it off for a picture turns it on again), drawing to the canvas
// with a viewport of the whole canvas. Three kinds of state, kept by different hands:
// - where to draw (framebuffer, viewport, scissor test): demo.js's. Before each
//   lesson.draw() it binds the frame's output (frame.bindOutput(): frame.target, the
//   view's viewport and scissor); a pass into an FBO comes back to it (withTarget,
//   framebuffer.js); after the views it is the canvas again.
// - the switches (capabilities, write masks, front face): whoever changes one sets
//   it back, as the lecture's listings do (gl.disable(gl.BLEND) after
//   gl.enable(gl.BLEND), depthMask(true) after depthMask(false)).
// - the settings of the tests and operations (blendFunc, stencilOp, cullFace,
//   polygonOffset…) and the program: a lesson sets them every time it turns their
//   capability on, so demo.js puts them back after each view (resetSettings).
//
// Each entry: what it is, the getParameter names it reads, their baseline values,
// and for a setting, how to set it back to them.
function baseline(gl) {
  return [
    ["blend", [gl.BLEND], [false]],
    ["blendFunc (source and destination RGB, then alpha)",
      [gl.BLEND_SRC_RGB, gl.BLEND_DST_RGB, gl.BLEND_SRC_ALPHA, gl.BLEND_DST_ALPHA], [gl.ONE, gl.ZERO, gl.ONE, gl.ZERO],
      (...factors) => gl.blendFuncSeparate(...factors)],
    ["blendEquation (RGB, alpha)", [gl.BLEND_EQUATION_RGB, gl.BLEND_EQUATION_ALPHA], [gl.FUNC_ADD, gl.FUNC_ADD],
      (...modes) => gl.blendEquationSeparate(...modes)],
    ["depth test", [gl.DEPTH_TEST], [true]],
    ["depthMask", [gl.DEPTH_WRITEMASK], [true]],
    ["depthFunc", [gl.DEPTH_FUNC], [gl.LESS], (func) => gl.depthFunc(func)],
    ["stencil test", [gl.STENCIL_TEST], [false]],
    ["stencilFunc (front: func, ref, mask; then back)",
      [gl.STENCIL_FUNC, gl.STENCIL_REF, gl.STENCIL_VALUE_MASK, gl.STENCIL_BACK_FUNC, gl.STENCIL_BACK_REF, gl.STENCIL_BACK_VALUE_MASK],
      [gl.ALWAYS, 0, 0xff, gl.ALWAYS, 0, 0xff], (func, ref, mask) => gl.stencilFunc(func, ref, mask)],
    ["stencilOp (front: fail, depth fail, pass; then back)",
      [gl.STENCIL_FAIL, gl.STENCIL_PASS_DEPTH_FAIL, gl.STENCIL_PASS_DEPTH_PASS,
        gl.STENCIL_BACK_FAIL, gl.STENCIL_BACK_PASS_DEPTH_FAIL, gl.STENCIL_BACK_PASS_DEPTH_PASS],
      [gl.KEEP, gl.KEEP, gl.KEEP, gl.KEEP, gl.KEEP, gl.KEEP], (fail, depthFail, pass) => gl.stencilOp(fail, depthFail, pass)],
    ["stencilMask (front, back)", [gl.STENCIL_WRITEMASK, gl.STENCIL_BACK_WRITEMASK], [0xff, 0xff]],
    ["cull face", [gl.CULL_FACE], [false]],
    ["cullFace", [gl.CULL_FACE_MODE], [gl.BACK], (mode) => gl.cullFace(mode)],
    ["frontFace", [gl.FRONT_FACE], [gl.CCW]],
    ["scissor test", [gl.SCISSOR_TEST], [false]],
    ["polygon offset fill", [gl.POLYGON_OFFSET_FILL], [false]],
    ["polygonOffset (factor, units)", [gl.POLYGON_OFFSET_FACTOR, gl.POLYGON_OFFSET_UNITS], [0, 0],
      (factor, units) => gl.polygonOffset(factor, units)],
    ["colorMask", [gl.COLOR_WRITEMASK], [[true, true, true, true]]],
    ["framebuffer (draw, read)", [gl.DRAW_FRAMEBUFFER_BINDING, gl.READ_FRAMEBUFFER_BINDING], ["canvas", "canvas"]],
    ["viewport", [gl.VIEWPORT], [[0, 0, gl.drawingBufferWidth, gl.drawingBufferHeight]]],
    ["program", [gl.CURRENT_PROGRAM], [null], () => gl.useProgram(null)],
  ];
}

// The stencil buffer has 8 bits: its masks are compared on those (WebGL starts
// them at ~0, the lessons set 0xff: the same mask).
function read(gl, name) {
  const value = gl.getParameter(name);
  if ([gl.STENCIL_VALUE_MASK, gl.STENCIL_BACK_VALUE_MASK, gl.STENCIL_WRITEMASK, gl.STENCIL_BACK_WRITEMASK].includes(name)) {
    return value & 0xff;
  }
  if (name === gl.DRAW_FRAMEBUFFER_BINDING || name === gl.READ_FRAMEBUFFER_BINDING) return value ? "a framebuffer object" : "canvas";
  if (name === gl.CURRENT_PROGRAM) return value ? "a program" : null;
  if (ArrayBuffer.isView(value)) return Array.from(value);
  return constantName(gl, name, value) ?? value;
}

// The state as it is now, by entry (plain values, constants by name: a page can hand it to a test).
export function readState(gl) {
  return Object.fromEntries(baseline(gl).map(([what, names]) => [what, names.map((name) => read(gl, name))]));
}

// What differs from the baseline, one line each ([] when nothing does).
export function stateDifferences(gl) {
  const state = readState(gl);
  return baseline(gl).flatMap(([what, names, values]) => {
    const actual = JSON.stringify(state[what]);
    const expected = JSON.stringify(names.map((name, index) => constantName(gl, name, values[index]) ?? values[index]));
    return actual === expected ? [] : [`${what}: ${actual}, baseline ${expected}`];
  });
}

// The settings back at the baseline (see above): demo.js calls it after each view.
export function resetSettings(gl) {
  for (const [, , values, reset] of baseline(gl)) reset?.(...values);
}

// The parameters whose values are GL constants, and the constants they take here.
const CONSTANT_PARAMETERS = ["BLEND_SRC_RGB", "BLEND_DST_RGB", "BLEND_SRC_ALPHA", "BLEND_DST_ALPHA", "BLEND_EQUATION_RGB",
  "BLEND_EQUATION_ALPHA", "DEPTH_FUNC", "STENCIL_FUNC", "STENCIL_BACK_FUNC", "STENCIL_FAIL", "STENCIL_PASS_DEPTH_FAIL",
  "STENCIL_PASS_DEPTH_PASS", "STENCIL_BACK_FAIL", "STENCIL_BACK_PASS_DEPTH_FAIL", "STENCIL_BACK_PASS_DEPTH_PASS",
  "CULL_FACE_MODE", "FRONT_FACE"];
const CONSTANTS = ["ZERO", "ONE", "SRC_COLOR", "ONE_MINUS_SRC_COLOR", "SRC_ALPHA", "ONE_MINUS_SRC_ALPHA", "DST_ALPHA",
  "ONE_MINUS_DST_ALPHA", "DST_COLOR", "ONE_MINUS_DST_COLOR", "SRC_ALPHA_SATURATE", "CONSTANT_COLOR",
  "ONE_MINUS_CONSTANT_COLOR", "CONSTANT_ALPHA", "ONE_MINUS_CONSTANT_ALPHA", "FUNC_ADD", "FUNC_SUBTRACT",
  "FUNC_REVERSE_SUBTRACT", "MIN", "MAX", "NEVER", "LESS", "EQUAL", "LEQUAL", "GREATER", "NOTEQUAL", "GEQUAL", "ALWAYS",
  "KEEP", "REPLACE", "INCR", "DECR", "INVERT", "INCR_WRAP", "DECR_WRAP", "FRONT", "BACK", "FRONT_AND_BACK", "CW", "CCW"];

function constantName(gl, name, value) {
  if (!CONSTANT_PARAMETERS.some((parameter) => gl[parameter] === name)) return undefined;
  return CONSTANTS.find((constant) => gl[constant] === value) ?? `0x${value.toString(16)}`;
}
