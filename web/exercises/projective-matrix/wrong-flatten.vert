#version 300 es
// Wrong: It only sets y to 0 (M[1][1] = 0), an orthographic squash straight down onto y = 0 that ignores the light and the plane.
// The objeto sombra: each caster vertex goes model → M → view → projection, where M
// is the shadow matrix of formula (2): it flattens the vertex onto the receiving plane
// along the line from the light. Here the shader builds M itself.

uniform mat4 projectionMatrix;
uniform mat4 viewMatrix;
uniform mat4 modelMatrix;
uniform vec3 lightPosition; // L_P, in world space
uniform vec4 plane;         // (N_x, N_y, N_z, d): the plane N·x + d = 0

layout(location = 0) in vec3 vertexPosition;

// The shadow lies on the floor: flatten the object by dropping its height.
mat4 shadowMatrix(vec3 light, vec4 plane) {
  mat4 M = mat4(1.0);
  M[1][1] = 0.0;
  return M;
}

void main() {
  gl_Position = projectionMatrix * viewMatrix * shadowMatrix(lightPosition, plane) * modelMatrix * vec4(vertexPosition, 1.0);
}
