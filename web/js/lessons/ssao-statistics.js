// How close the SSAO lesson comes to the ray-traced reference (view=error): the
// mean |SSAO − reference| and their correlation, and the status line that says so.

// Over the pixels where both see a surface, each reference pixel (`pixels`, the
// reference's ImageData) against the SSAO pixel it covers.
export function compareWithReference(gl, accessibility, gBuffer, pixels) {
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

// The status line for them (as info()'s reference carries them).
export function statisticsStatus({ meanError, correlation, pixels }, t) {
  return { text: t("ssao.status.error", { mean: meanError.toFixed(3), correlation: correlation.toFixed(3), pixels }) };
}
