#version 300 es
precision highp float;
// SSAO pass 2: each pixel's occlusion from `samples` neighbours chosen at random
// (the lecture): a neighbour q seen from the pixel's point p, with n the pixel's
// normal, v = (q − p)/|q − p| and d = |q − p|, occludes max(0, dot(n, v)) · 1/(1 + d).
// The neighbours are a seeded kernel of offsets in the unit disk, scaled to the
// `radius` (world units) projected at the pixel's depth and rotated per pixel by a
// tiled noise texture. Out: the accessibility 1 − strength · mean occlusion.

// #include "ssao-position.glsl"

const int MAX_SAMPLES = 64;
uniform vec2 kernel[MAX_SAMPLES];
uniform int samples;
uniform float radius;
uniform float strength;
uniform bool noise;
uniform sampler2D rotationNoise; // NOISE_SIZE² texels (ssao.js), REPEAT: (cos θ, sin θ) · 0.5 + 0.5

out vec4 accessibility;

void main() {
  vec2 uv = gl_FragCoord.xy / viewportSize;
  float centreDepth = texture(eyeDepth, uv).r;
  if (centreDepth == 0.0) { // background: nothing to occlude
    accessibility = vec4(1.0);
    return;
  }
  vec3 n = texture(normals, uv).xyz;
  vec3 p = eyePosition(uv, centreDepth);
  // One texel per pixel, the texture tiled over the screen.
  vec2 tile = gl_FragCoord.xy / vec2(textureSize(rotationNoise, 0));
  vec2 rotation = noise ? texture(rotationNoise, tile).xy * 2.0 - 1.0 : vec2(1.0, 0.0);
  mat2 rotate = mat2(rotation.x, rotation.y, -rotation.y, rotation.x);
  // `radius` world units at this depth, in pixels: what the projection maps it to.
  vec2 pixels = radius * projectionScale * 0.5 * viewportSize / centreDepth;

  float occlusion = 0.0;
  for (int i = 0; i < MAX_SAMPLES; i++) {
    if (i >= samples) break;
    // The neighbour's texel centre: this pixel's centre moved by the rounded offset.
    vec2 neighbour = (floor(gl_FragCoord.xy + rotate * kernel[i] * pixels) + 0.5) / viewportSize;
    float depth = texture(eyeDepth, neighbour).r;
    vec3 toNeighbour = eyePosition(neighbour, depth) - p;
    float d = max(length(toNeighbour), 1e-4); // the pixel itself: toNeighbour = 0, no occlusion
    float seen = depth > 0.0 ? 1.0 : 0.0;     // the background occludes nothing
    occlusion += seen * max(0.0, dot(n, toNeighbour / d)) * (1.0 / (1.0 + d));
  }
  occlusion /= float(samples);
  accessibility = vec4(vec3(clamp(1.0 - strength * occlusion, 0.0, 1.0)), 1.0);
}
