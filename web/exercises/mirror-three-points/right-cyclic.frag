#version 300 es
// Right: takes both edges from p1 in the same turning order, cross(p2 − p1, p0 − p1), and d from p1: the same plane.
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

// The plane of the mirror, from p1 this time.
vec4 mirrorPlane() {
  vec3 a = p2 - p1;
  vec3 b = p0 - p1;
  vec3 normal = normalize(cross(a, b));
  float d = -dot(normal, p1);
  return vec4(normal, d);
}

// Formula (L1).
mat4 symmetry(vec4 plane) {
  mat4 R = mat4(mat3(1.0) - 2.0 * outerProduct(plane.xyz, plane.xyz));
  R[3].xyz = -2.0 * plane.w * plane.xyz;
  return R;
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
