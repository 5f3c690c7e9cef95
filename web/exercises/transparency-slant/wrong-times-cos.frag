#version 300 es
// Wrong: raises the transmittance to cos θ instead of 1 / cos θ: the slanted glass comes out clearer than head-on, the other way round.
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
  float opacity = 1.0 - pow(1.0 - material.alpha, abs(dot(n, V)));
  fragmentColor = vec4(phong(n, L, V, material.Ka * tint, material.Kd * tint, 1.0), opacity);
}
