#version 300 es
// Right: writes the sixteen entries of R one by one in mat4(...), column after column, with the cross product divided by its length.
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

// The normal from the cross product of two edges, made unit by hand.
vec4 mirrorPlane() {
  vec3 c = cross(p1 - p0, p2 - p0);
  vec3 n = c / length(c);
  return vec4(n, -(n.x * p0.x + n.y * p0.y + n.z * p0.z));
}

// Column by column: mat4 takes the first column first.
mat4 symmetry(vec4 plane) {
  float nx = plane.x, ny = plane.y, nz = plane.z, d = plane.w;
  return mat4(
    1.0 - 2.0 * nx * nx, -2.0 * ny * nx, -2.0 * nz * nx, 0.0,
    -2.0 * nx * ny, 1.0 - 2.0 * ny * ny, -2.0 * nz * ny, 0.0,
    -2.0 * nx * nz, -2.0 * ny * nz, 1.0 - 2.0 * nz * nz, 0.0,
    -2.0 * nx * d, -2.0 * ny * d, -2.0 * nz * d, 1.0);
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
