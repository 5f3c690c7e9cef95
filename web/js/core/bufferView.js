import { FAR, NEAR } from "./camera.js";
import { createFramebuffer } from "./framebuffer.js";
import { loadProgram } from "./program.js";

// Buffer views: the lesson draws into an FBO exactly as it would to the canvas,
// then one full-screen pass shows the buffer the student asked for.
export async function loadBufferViews(gl) {
  const depthView = await loadProgram(gl, "/static/shaders/fullscreen.vert", "/static/shaders/depth-view.frag");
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
    },
  };
}
