#version 300 es
// Wrong: It writes the outer product the other way round, N Lᵀ instead of L Nᵀ (outerProduct(plane, L) for outerProduct(L, plane)), which is not M.
// The objeto sombra: each caster vertex goes model → M → view → projection, where M
// is the shadow matrix of formula (2): it flattens the vertex onto the receiving plane
// along the line from the light. Here the shader builds M itself.

uniform mat4 projectionMatrix;
uniform mat4 viewMatrix;
uniform mat4 modelMatrix;
uniform vec3 lightPosition; // L_P, in world space
uniform vec4 plane;         // (N_x, N_y, N_z, d): the plane N·x + d = 0

layout(location = 0) in vec3 vertexPosition;

// Formula (2) in matrix form: M = (N·L + d) I - L N^T, with L = (L_P, 1) and N = plane.
mat4 shadowMatrix(vec3 light, vec4 plane) {
  vec4 L = vec4(light, 1.0);
  return mat4(dot(plane, L)) - outerProduct(plane, L);
}

void main() {
  gl_Position = projectionMatrix * viewMatrix * shadowMatrix(lightPosition, plane) * modelMatrix * vec4(vertexPosition, 1.0);
}
