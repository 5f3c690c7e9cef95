#version 300 es
precision highp float;
// The reflected scene, for both methods: phong.frag plus a clip plane. Each
// fragment is taken back to where it comes from in the real scene (`reflection`:
// the symmetry R when the objects themselves are reflected, the stencil method;
// the identity when the camera is, render-to-texture). Only what lies in front of
// the mirror (N·x + d ≥ 0 there) can be seen in it: the rest is discarded.
// The checkerboard is taken there too, so the reflected floor keeps its cells.

// #include "phong-light.glsl"

uniform mat4 reflection;
uniform vec4 clipPlane; // the mirror's plane (Nx, Ny, Nz, d) in world space

in vec3 N;
in vec3 ec;
in vec3 worldPosition;

out vec4 fragmentColor;

void main() {
  vec3 original = (reflection * vec4(worldPosition, 1.0)).xyz;
  if (dot(clipPlane, vec4(original, 1.0)) < 0.0) discard; // behind the mirror
  vec3 tint = checkerTintAt(original);
  vec3 n = normalize(N);
  vec3 L = normalize(light.position - ec);
  vec3 V = normalize(-ec);
  fragmentColor = vec4(phong(n, L, V, material.Ka * tint, material.Kd * tint, 1.0), material.alpha);
}
