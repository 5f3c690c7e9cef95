#version 300 es
// Wrong: It hard-codes N = (0, 1, 0) and d = 0, the matrix of the horizontal floor through the origin only, and ignores the plane it is given.
// The objeto sombra: each caster vertex goes model → M → view → projection, where M
// is the shadow matrix of formula (2): it flattens the vertex onto the receiving plane
// along the line from the light. Here the shader builds M itself.

uniform mat4 projectionMatrix;
uniform mat4 viewMatrix;
uniform mat4 modelMatrix;
uniform vec3 lightPosition; // L_P, in world space
uniform vec4 plane;         // (N_x, N_y, N_z, d): the plane N·x + d = 0

layout(location = 0) in vec3 vertexPosition;

// Formula (2) for the floor y = 0: N = (0, 1, 0), d = 0, so N·L = L_y.
mat4 shadowMatrix(vec3 light, vec4 plane) {
  vec3 N = vec3(0.0, 1.0, 0.0);
  float d = 0.0;
  float NdotL = dot(N, light);
  return mat4(
    NdotL + d - light.x * N.x, -light.y * N.x, -light.z * N.x, -N.x,
    -light.x * N.y, NdotL + d - light.y * N.y, -light.z * N.y, -N.y,
    -light.x * N.z, -light.y * N.z, NdotL + d - light.z * N.z, -N.z,
    -light.x * d, -light.y * d, -light.z * d, NdotL);
}

void main() {
  gl_Position = projectionMatrix * viewMatrix * shadowMatrix(lightPosition, plane) * modelMatrix * vec4(vertexPosition, 1.0);
}
