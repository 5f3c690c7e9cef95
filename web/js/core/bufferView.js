import { FAR, NEAR } from "./camera.js";
import { createFramebuffer } from "./framebuffer.js";
import { resetSettings } from "./glState.js";
import { loadProgram } from "./program.js";

// One colour per stencil value, as bytes: 0..7 each its own, the last for 8 and above.
export const STENCIL_PALETTE = [
  [20, 20, 26],
  [230, 76, 64],
  [64, 179, 89],
  [64, 115, 230],
  [242, 204, 51],
  [179, 89, 217],
  [51, 204, 217],
  [242, 140, 38],
  [255, 255, 255],
];
const STENCIL_VALUES_PAINTED = STENCIL_PALETTE.length - 1;

// Buffer views: the lesson draws into an FBO exactly as it would to the canvas,
// then one full-screen pass shows the buffer the student asked for. Each starts
// and ends at the baseline (glState.js).
export async function loadBufferViews(gl) {
  const [depthView, flat] = await Promise.all([
    loadProgram(gl, "/static/shaders/fullscreen.vert", "/static/shaders/depth-view.frag"),
    loadProgram(gl, "/static/shaders/fullscreen.vert", "/static/shaders/flat-colour.frag"),
  ]);
  const target = createFramebuffer(gl);

  return {
    target,
    // Eye-space depths from `closest` to `farthest` map to black..white.
    showDepth(closest, farthest) {
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      gl.viewport(0, 0, target.width, target.height);
      gl.disable(gl.DEPTH_TEST);
      gl.useProgram(depthView.program);
      gl.activeTexture(gl.TEXTURE0);
      gl.bindTexture(gl.TEXTURE_2D, target.depth);
      gl.uniform1i(depthView.uniforms.depthTexture, 0);
      gl.uniform1f(depthView.uniforms.near, NEAR);
      gl.uniform1f(depthView.uniforms.far, FAR);
      gl.uniform1f(depthView.uniforms.closest, closest);
      gl.uniform1f(depthView.uniforms.farthest, farthest);
      gl.drawArrays(gl.TRIANGLES, 0, 3);
      gl.bindTexture(gl.TEXTURE_2D, null);
      gl.enable(gl.DEPTH_TEST);
      resetSettings(gl);
    },
    // WebGL 2 cannot sample a stencil buffer, so we count instead: one full-screen
    // draw per value i that only passes where the stencil holds i, painted in the
    // palette's colour i. Returns how many pixels hold each value.
    showStencil() {
      gl.bindFramebuffer(gl.FRAMEBUFFER, target.framebuffer);
      gl.viewport(0, 0, target.width, target.height);
      gl.disable(gl.DEPTH_TEST);
      gl.useProgram(flat.program);
      gl.enable(gl.STENCIL_TEST);
      gl.stencilMask(0x00); // look, do not touch
      gl.stencilOp(gl.KEEP, gl.KEEP, gl.KEEP);
      STENCIL_PALETTE.forEach((colour, value) => {
        if (value < STENCIL_VALUES_PAINTED) gl.stencilFunc(gl.EQUAL, value, 0xff);
        else gl.stencilFunc(gl.LESS, STENCIL_VALUES_PAINTED - 1, 0xff); // 7 < stencil: 8 and above
        gl.uniform4fv(flat.uniforms.colour, [...colour.map((byte) => byte / 255), 1]);
        gl.drawArrays(gl.TRIANGLES, 0, 3);
      });
      gl.disable(gl.STENCIL_TEST);
      gl.stencilMask(0xff);
      gl.enable(gl.DEPTH_TEST);
      resetSettings(gl);
      const counts = countColours(gl, target);
      gl.bindFramebuffer(gl.READ_FRAMEBUFFER, target.framebuffer);
      gl.bindFramebuffer(gl.DRAW_FRAMEBUFFER, null);
      const { width, height } = target;
      gl.blitFramebuffer(0, 0, width, height, 0, 0, width, height, gl.COLOR_BUFFER_BIT, gl.NEAREST);
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      return counts;
    },
  };
}

// Pixels of each palette colour in the painted stencil view (for the legend).
function countColours(gl, target) {
  const pixels = new Uint8Array(target.width * target.height * 4);
  gl.readPixels(0, 0, target.width, target.height, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
  const index = new Map(STENCIL_PALETTE.map(([r, g, b], value) => [(r << 16) | (g << 8) | b, value]));
  const counts = STENCIL_PALETTE.map(() => 0);
  for (let i = 0; i < pixels.length; i += 4) {
    const value = index.get((pixels[i] << 16) | (pixels[i + 1] << 8) | pixels[i + 2]);
    if (value !== undefined) counts[value] += 1;
  }
  return counts;
}
