#version 300 es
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
  fragmentColor = vec4(phong(n, L, V, material.Ka * tint, material.Kd * tint, 1.0), material.alpha);
  float transmittance = pow(1.0 - material.alpha, 1.0 / abs(dot(n, V)));
  fragmentColor.a = 1.0 - transmittance;
}
