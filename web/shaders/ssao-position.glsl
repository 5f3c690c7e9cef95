// The G-buffer of SSAO pass 1 (normal and depth per pixel), read back as eye-space
// positions, shared by ssao.frag and ssao-blur.frag. Reads go through texture() on
// NEAREST, CLAMP_TO_EDGE samplers: each lands on one texel, and the sampler clamps
// at the borders (integer texel arithmetic costs far more on a software renderer).

uniform sampler2D normals;           // RGBA16F: eye-space normal
uniform highp sampler2D eyeDepth;    // R32F: eye depth −z, 0 for the background
uniform vec2 projectionScale;        // P[0][0] and P[1][1] of the camera's projection
uniform vec2 viewportSize;

// The eye-space point seen at the texel centre `uv`: its ray, at its depth.
vec3 eyePosition(vec2 uv, float depth) {
  return vec3((uv * 2.0 - 1.0) * depth / projectionScale, -depth);
}
