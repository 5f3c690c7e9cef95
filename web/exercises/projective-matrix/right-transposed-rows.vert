#version 300 es
// Right: It writes M row by row, as the lecture prints it, and transposes the result to make up for mat4(...) taking columns.
// The objeto sombra: each caster vertex goes model → M → view → projection, where M
// is the shadow matrix of formula (2): it flattens the vertex onto the receiving plane
// along the line from the light. Here the shader builds M itself.

uniform mat4 projectionMatrix;
uniform mat4 viewMatrix;
uniform mat4 modelMatrix;
uniform vec3 lightPosition; // L_P, in world space
uniform vec4 plane;         // (N_x, N_y, N_z, d): the plane N·x + d = 0

layout(location = 0) in vec3 vertexPosition;

// Formula (2), written row by row as on the slide; mat4(...) takes columns, so the
// rows go in as columns and transpose() puts them back.
mat4 shadowMatrix(vec3 light, vec4 plane) {
  vec3 N = plane.xyz;
  float d = plane.w;
  float NdotL = dot(N, light);
  mat4 rows = mat4(
    NdotL + d - light.x * N.x, -light.x * N.y, -light.x * N.z, -light.x * d,
    -light.y * N.x, NdotL + d - light.y * N.y, -light.y * N.z, -light.y * d,
    -light.z * N.x, -light.z * N.y, NdotL + d - light.z * N.z, -light.z * d,
    -N.x, -N.y, -N.z, NdotL);
  return transpose(rows);
}

void main() {
  gl_Position = projectionMatrix * viewMatrix * shadowMatrix(lightPosition, plane) * modelMatrix * vec4(vertexPosition, 1.0);
}
