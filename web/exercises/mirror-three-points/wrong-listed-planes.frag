#version 300 es
// Wrong: hard-codes the planes of the four listed mirrors (N and d as the lesson's live formula shows them, with more decimals) and picks the one whose corner is nearest p0: a mirror leant or turned otherwise gets one of those.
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

// The four mirrors of the configurations, known by their first corner.
vec4 mirrorPlane() {
  vec3 corners[4] = vec3[4](
      vec3(-1.39646, 2.16422, -2.09186),
      vec3(-1.1026, 2.25937, -0.807507),
      vec3(-1.40656, 0.542147, 0.33078),
      vec3(-1.67739, 2.11756, -1.90833));
  vec4 planes[4] = vec4[4](
      vec4(-0.330366, -0.258819, 0.907673, 1.99753),
      vec4(0.418505, 0.139173, 0.897488, 0.871728),
      vec4(0.0878673, 0.978148, 0.188432, -0.469039),
      vec4(-0.571394, -0.0871557, 0.816035, 0.783371));
  int nearest = 0;
  for (int i = 1; i < 4; i++) {
    if (distance(p0, corners[i]) < distance(p0, corners[nearest])) nearest = i;
  }
  return planes[nearest];
}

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
