#version 300 es
// Right: It builds M from four vec4 columns, column j being (N·L + d) e_j minus N_j (L, 1).
// The objeto sombra: each caster vertex goes model → M → view → projection, where M
// is the shadow matrix of formula (2): it flattens the vertex onto the receiving plane
// along the line from the light. Here the shader builds M itself.

uniform mat4 projectionMatrix;
uniform mat4 viewMatrix;
uniform mat4 modelMatrix;
uniform vec3 lightPosition; // L_P, in world space
uniform vec4 plane;         // (N_x, N_y, N_z, d): the plane N·x + d = 0

layout(location = 0) in vec3 vertexPosition;

// Formula (2), column by column: column j of M is (N·L + d) e_j - plane[j] * (L_P, 1).
mat4 shadowMatrix(vec3 light, vec4 plane) {
  vec4 L = vec4(light, 1.0);
  float k = dot(plane, L);
  vec4 c0 = vec4(k, 0.0, 0.0, 0.0) - plane.x * L;
  vec4 c1 = vec4(0.0, k, 0.0, 0.0) - plane.y * L;
  vec4 c2 = vec4(0.0, 0.0, k, 0.0) - plane.z * L;
  vec4 c3 = vec4(0.0, 0.0, 0.0, k) - plane.w * L;
  return mat4(c0, c1, c2, c3);
}

void main() {
  gl_Position = projectionMatrix * viewMatrix * shadowMatrix(lightPosition, plane) * modelMatrix * vec4(vertexPosition, 1.0);
}
