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
  // TODO: material.alpha is the opacity of the glass seen head-on. Seen at the angle θ
  // from its normal, light crosses a longer path through it (Beer–Lambert): write the
  // opacity of that path, 1 − (1 − α)^(1 / cos θ), with cos θ = |n · V|.
  fragmentColor = vec4(phong(n, L, V, material.Ka * tint, material.Kd * tint, 1.0), material.alpha);
}
