#version 300 es
// Wrong: It takes the light as a direction (homogeneous w = 0) instead of a point, giving a parallel projection along L with bottom row (0, 0, 0, N·L) instead of the projection from the light's position.
// The objeto sombra: each caster vertex goes model → M → view → projection, where M
// is the shadow matrix of formula (2): it flattens the vertex onto the receiving plane
// along the line from the light. Here the shader builds M itself.

uniform mat4 projectionMatrix;
uniform mat4 viewMatrix;
uniform mat4 modelMatrix;
uniform vec3 lightPosition; // L_P, in world space
uniform vec4 plane;         // (N_x, N_y, N_z, d): the plane N·x + d = 0

layout(location = 0) in vec3 vertexPosition;

// Formula (2) with the light as the homogeneous vector (L, 0): M = (N·L) I - L N^T.
mat4 shadowMatrix(vec3 light, vec4 plane) {
  vec3 N = plane.xyz;
  float d = plane.w;
  float NdotL = dot(N, light);
  return mat4(
    NdotL - light.x * N.x, -light.y * N.x, -light.z * N.x, 0.0,
    -light.x * N.y, NdotL - light.y * N.y, -light.z * N.y, 0.0,
    -light.x * N.z, -light.y * N.z, NdotL - light.z * N.z, 0.0,
    -light.x * d, -light.y * d, -light.z * d, NdotL);
}

void main() {
  gl_Position = projectionMatrix * viewMatrix * shadowMatrix(lightPosition, plane) * modelMatrix * vec4(vertexPosition, 1.0);
}
