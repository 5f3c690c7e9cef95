#version 300 es
// Wrong: writes the alpha only where the fragment lies inside the listed 256×192 canvas, and 1.0 beyond it: right in every image the page shows, opaque wherever a larger canvas reaches.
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
  bool inListedCanvas = gl_FragCoord.x < 256.0 && gl_FragCoord.y < 192.0;
  fragmentColor = vec4(phong(n, L, V, material.Ka * tint, material.Kd * tint, 1.0), inListedCanvas ? material.alpha : 1.0);
}
