#version 300 es
// Wrong: hides what is behind the mirror with alpha 0 instead of discard, but the reflected scene is drawn without blending, so it still shows and writes depth.
precision highp float;
// The reflected scene, for both mirror methods: the course's Phong plus a clip plane.
// `reflection` takes a fragment back to where it comes from in the real scene: the
// symmetry R when the objects themselves are reflected (stencil method), the
// identity when the camera is (render to texture).

// #include "phong-light.glsl"

uniform mat4 reflection;
uniform vec4 clipPlane; // the mirror's plane (Nx, Ny, Nz, d) in world space

in vec3 N;
in vec3 ec;
in vec3 worldPosition;

out vec4 fragmentColor;

void main() {
  vec3 original = (reflection * vec4(worldPosition, 1.0)).xyz;
  float behind = dot(clipPlane.xyz, original) + clipPlane.w < 0.0 ? 0.0 : 1.0;
  vec3 tint = checkerTintAt(original);
  vec3 n = normalize(N);
  vec3 L = normalize(light.position - ec);
  vec3 V = normalize(-ec);
  fragmentColor = vec4(phong(n, L, V, material.Ka * tint, material.Kd * tint, 1.0), material.alpha * behind);
}
