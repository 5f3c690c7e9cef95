#version 300 es
precision highp float;
// SSAO pass 3: the occlusion smoothed over the 4×4 block that the rotation noise
// repeats in, so the noise's pattern averages out. `bilateral` weighs each
// neighbour by how close its depth is to the pixel's (a Gaussian of the depth
// difference, σ = 2 % of the depth): occlusion does not bleed across silhouettes.
// The 16 taps are written out (TAP): a software renderer runs loops far slower.

// #include "ssao-position.glsl"

uniform sampler2D rawOcclusion;
uniform bool bilateral;

out vec4 accessibility;

#define BOX_TAP(X, Y) sum += textureOffset(rawOcclusion, uv, ivec2(X, Y)).r;
#define BILATERAL_TAP(X, Y) \
  difference = textureOffset(eyeDepth, uv, ivec2(X, Y)).r - depth; \
  weight = exp(-(difference * difference) / (sigma * sigma)); \
  sum += weight * textureOffset(rawOcclusion, uv, ivec2(X, Y)).r; \
  weights += weight;
#define BLOCK(TAP) \
  TAP(-2, -2) TAP(-1, -2) TAP(0, -2) TAP(1, -2) \
  TAP(-2, -1) TAP(-1, -1) TAP(0, -1) TAP(1, -1) \
  TAP(-2,  0) TAP(-1,  0) TAP(0,  0) TAP(1,  0) \
  TAP(-2,  1) TAP(-1,  1) TAP(0,  1) TAP(1,  1)

void main() {
  vec2 uv = gl_FragCoord.xy / viewportSize;
  float depth = texture(eyeDepth, uv).r;
  if (depth == 0.0) {
    accessibility = vec4(1.0);
    return;
  }
  float sum = 0.0;
  float weights = 16.0;
  if (bilateral) {
    float sigma = 0.02 * depth;
    float difference, weight;
    weights = 0.0;
    BLOCK(BILATERAL_TAP)
  } else {
    BLOCK(BOX_TAP)
  }
  accessibility = vec4(vec3(sum / weights), 1.0);
}
