#version 300 es
precision highp float;
// SSAO pass 1: what the occlusion pass needs of each pixel, into two textures of one
// FBO: the eye-space normal (RGBA16F) and the eye-space depth −z (R32F; 0 where
// nothing is drawn).

in vec3 N;
in vec3 ec;
in vec3 worldPosition;

layout(location = 0) out vec4 normal;
layout(location = 1) out float depth;

void main() {
  vec3 n = normalize(N);
  // A one-sided plane seen from behind: the surface the camera sees faces it.
  normal = vec4(gl_FrontFacing ? n : -n, 1.0);
  depth = -ec.z;
}
