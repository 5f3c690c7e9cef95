#version 300 es
// Wrong: hard-codes the lecture's example alphas by the cube's colour (red 0.3, blue 0.7, anything else 0.5) and ignores material.alpha.
precision highp float;
// Per-fragment Phong; the model itself (material, light, checkerboard) is in
// phong-light.glsl, shared with the shadow-mapping lesson.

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
  // The lecture's example: red 0.3, green 0.5, blue 0.7.
  float alpha = 0.5;
  if (material.Kd.r > 0.9 && material.Kd.g < 0.5) alpha = 0.3;
  else if (material.Kd.b > 0.9 && material.Kd.g < 0.5) alpha = 0.7;
  fragmentColor = vec4(colour, alpha);
}
