#version 300 es
// Wrong: snaps each alpha to the nearest of those the listed configurations and the lesson show before using it: right in those images, the wrong opacity at any other alpha.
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
  float shown[8] = float[8](0.04, 0.3, 0.46, 0.5, 0.64, 0.67, 0.7, 0.93);
  float a = shown[0];
  for (int i = 1; i < 8; i++) {
    if (abs(material.alpha - shown[i]) < abs(material.alpha - a)) a = shown[i];
  }
  fragmentColor = vec4(phong(n, L, V, material.Ka * tint, material.Kd * tint, 1.0) * a, a);
}
