// An off-screen framebuffer (FBO) whose colour and depth are textures, so a later
// pass can read them: the buffer views, the mirror's texture and SSAO's buffers.
// `colors` names the internal format of each colour attachment (COLOR_ATTACHMENT0,
// 1, …: a shader with several outputs fills them all); `depth: false` leaves the
// depth attachment out (a full-screen pass needs none); `filter: "LINEAR"` makes the
// colour textures read bilinearly when they are resampled (the depth stays NEAREST).
const COLOR_FORMATS = {
  RGBA8: ["RGBA8", "RGBA", "UNSIGNED_BYTE"],
  R8: ["R8", "RED", "UNSIGNED_BYTE"],
  // Renderable only with EXT_color_buffer_float:
  RGBA16F: ["RGBA16F", "RGBA", "HALF_FLOAT"],
  R32F: ["R32F", "RED", "FLOAT"],
};

export function createFramebuffer(gl, { colors: colorFormats = ["RGBA8"], depth: withDepth = true, filter = "NEAREST" } = {}) {
  const formats = colorFormats.map((name) => COLOR_FORMATS[name].map((constant) => gl[constant]));
  const framebuffer = gl.createFramebuffer();
  const colors = formats.map(() => gl.createTexture());
  const depth = withDepth ? gl.createTexture() : null;
  const target = { framebuffer, color: colors[0], colors, depth, width: 0, height: 0 };

  target.resize = (width, height) => {
    if (width === target.width && height === target.height) return;
    Object.assign(target, { width, height });
    gl.bindFramebuffer(gl.FRAMEBUFFER, framebuffer);
    formats.forEach(([internalFormat, format, type], index) => {
      gl.bindTexture(gl.TEXTURE_2D, colors[index]);
      gl.texImage2D(gl.TEXTURE_2D, 0, internalFormat, width, height, 0, format, type, null);
      sampling(gl, gl[filter]);
      gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0 + index, gl.TEXTURE_2D, colors[index], 0);
    });
    gl.drawBuffers(colors.map((_, index) => gl.COLOR_ATTACHMENT0 + index));
    if (depth) {
      // Depth and stencil together, so lessons that use the stencil buffer still work.
      gl.bindTexture(gl.TEXTURE_2D, depth);
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.DEPTH24_STENCIL8, width, height, 0, gl.DEPTH_STENCIL, gl.UNSIGNED_INT_24_8, null);
      sampling(gl, gl.NEAREST);
      gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.DEPTH_STENCIL_ATTACHMENT, gl.TEXTURE_2D, depth, 0);
    }
    gl.bindTexture(gl.TEXTURE_2D, null);
    const status = gl.checkFramebufferStatus(gl.FRAMEBUFFER);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    if (status !== gl.FRAMEBUFFER_COMPLETE) throw new Error(`framebuffer incomplete: 0x${status.toString(16)}`);
  };
  return target;
}

// Frees what createFramebuffer made: the FBO and its textures.
export function deleteFramebuffer(gl, target) {
  gl.deleteFramebuffer(target.framebuffer);
  target.colors.forEach((texture) => gl.deleteTexture(texture));
  if (target.depth) gl.deleteTexture(target.depth);
}

function sampling(gl, filter) {
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, filter);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, filter);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
}
