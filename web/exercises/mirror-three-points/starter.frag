#version 300 es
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

// TODO: the plane through p0, p1 and p2 as (Nx, Ny, Nz, d), the plane N·x + d = 0, with
// N of length 1 pointing out of the mirror's front.
vec4 mirrorPlane() {
  return vec4(0.0, 0.0, 1.0, 0.0);
}

// TODO: the symmetry about `plane`, formula (L1): R = I − 2 N Nᵀ with the translation
// −2 d N. GLSL's mat4(...) constructor takes COLUMNS, and R[j] is column j.
mat4 symmetry(vec4 plane) {
  return mat4(1.0);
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
