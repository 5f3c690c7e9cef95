#version 300 es
// Per-fragment Phong: the vertex shader only moves things to eye space
// (phong-vertex.glsl, shared with the shadow-mapping lesson).

// #include "phong-vertex.glsl"

void main() {
  gl_Position = phongVertex();
}
