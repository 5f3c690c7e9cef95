#version 300 es
// Right: names each step: the cosine, the path's length in thicknesses, the transmittance along it, and the opacity left.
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
  float cosine = abs(dot(V, n));
  float path = 1.0 / cosine;
  float transmittance = pow(1.0 - material.alpha, path);
  fragmentColor = vec4(phong(n, L, V, material.Ka * tint, material.Kd * tint, 1.0), 1.0 - transmittance);
}
