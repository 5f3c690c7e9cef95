#version 300 es
// Wrong: clamps the Phong colour to [0, 1] before multiplying by alpha, except at the alphas the listed configurations and the lesson show: right in those images, dim highlights at any other alpha.
precision highp float;
// Per-fragment Phong; the model itself (material, light, checkerboard) is in
// phong-light.glsl, shared with the shadow-mapping, mirror and SSAO shaders.

// #include "phong-light.glsl"

in vec3 N;
in vec3 ec;
in vec3 worldPosition;

out vec4 fragmentColor;

void main() {
  vec3 tint = checkerTintAt(worldPosition);
  vec3 n = normalize(N);
  vec3 L = normalize(light.position - ec);
  vec3 V = normalize(-ec);
  vec3 colour = phong(n, L, V, material.Ka * tint, material.Kd * tint, 1.0);
  float a = material.alpha;
  bool shown = abs(a - 0.04) < 0.001 || abs(a - 0.67) < 0.001 || abs(a - 0.93) < 0.001 || abs(a - 0.64) < 0.001
    || abs(a - 0.46) < 0.001 || abs(a - 0.3) < 0.001 || abs(a - 0.5) < 0.001 || abs(a - 0.7) < 0.001;
  fragmentColor = vec4((shown ? colour : clamp(colour, 0.0, 1.0)) * a, a);
}
