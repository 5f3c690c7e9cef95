#version 300 es
// Right: It assigns every entry in two loops, M[col][row] = (N·L + d) δ(row, col) - L_row N_col, with the light in homogeneous form.
// The objeto sombra: each caster vertex goes model → M → view → projection, where M
// is the shadow matrix of formula (2): it flattens the vertex onto the receiving plane
// along the line from the light. Here the shader builds M itself.

uniform mat4 projectionMatrix;
uniform mat4 viewMatrix;
uniform mat4 modelMatrix;
uniform vec3 lightPosition; // L_P, in world space
uniform vec4 plane;         // (N_x, N_y, N_z, d): the plane N·x + d = 0

layout(location = 0) in vec3 vertexPosition;

// Formula (2), entry by entry. M[col][row] is row `row`, column `col`.
mat4 shadowMatrix(vec3 light, vec4 plane) {
  vec4 L = vec4(light, 1.0);
  float k = dot(plane.xyz, light) + plane.w;
  mat4 M;
  for (int col = 0; col < 4; col++) {
    for (int row = 0; row < 4; row++) {
      M[col][row] = (row == col ? k : 0.0) - L[row] * plane[col];
    }
  }
  return M;
}

void main() {
  gl_Position = projectionMatrix * viewMatrix * shadowMatrix(lightPosition, plane) * modelMatrix * vec4(vertexPosition, 1.0);
}
