#version 300 es
// Wrong: types formula (L1) row by row into mat4(...), which takes columns: R transposed, so the translation −2 d N lands in the bottom row, where it only changes w.
precision highp float;
// The reflected scene of the symmetry method (method = stencil): the objects arrive
// already transformed by R, so each fragment's worldPosition is a reflected point. This
// shader gets no ready-made plane nor R: only three of the mirror's corners, and it
// builds both itself, to take the fragment back to the real scene and clip it there.

// #include "phong-light.glsl"

// Three corners of the mirror in world space, counter-clockwise seen from its front.
uniform vec3 p0;
uniform vec3 p1;
uniform vec3 p2;

in vec3 N;
in vec3 ec;
in vec3 worldPosition;

out vec4 fragmentColor;

vec4 mirrorPlane() {
  vec3 normal = normalize(cross(p1 - p0, p2 - p0));
  return vec4(normal, -dot(normal, p0));
}

mat4 symmetry(vec4 plane) {
  vec3 n = plane.xyz;
  float d = plane.w;
  return mat4(
    1.0 - 2.0 * n.x * n.x, -2.0 * n.x * n.y, -2.0 * n.x * n.z, -2.0 * n.x * d,
    -2.0 * n.y * n.x, 1.0 - 2.0 * n.y * n.y, -2.0 * n.y * n.z, -2.0 * n.y * d,
    -2.0 * n.z * n.x, -2.0 * n.z * n.y, 1.0 - 2.0 * n.z * n.z, -2.0 * n.z * d,
    0.0, 0.0, 0.0, 1.0);
}

void main() {
  vec4 plane = mirrorPlane();
  vec4 homogeneous = symmetry(plane) * vec4(worldPosition, 1.0);
  vec3 original = homogeneous.xyz / homogeneous.w; // back to Cartesian coordinates
  if (dot(plane, vec4(original, 1.0)) < 0.0) discard; // behind the mirror
  vec3 tint = checkerTintAt(original);
  vec3 n = normalize(N);
  vec3 L = normalize(light.position - ec);
  vec3 V = normalize(-ec);
  fragmentColor = vec4(phong(n, L, V, material.Ka * tint, material.Kd * tint, 1.0), material.alpha);
}
