#version 300 es
// Wrong: Its bottom-right entry is -d instead of N·L, so w = -(N·P + d) is negative for every point above the floor and the whole shadow is clipped away.
// The objeto sombra: each caster vertex goes model → M → view → projection, where M
// is the shadow matrix of formula (2): it flattens the vertex onto the receiving plane
// along the line from the light. Here the shader builds M itself.

uniform mat4 projectionMatrix;
uniform mat4 viewMatrix;
uniform mat4 modelMatrix;
uniform vec3 lightPosition; // L_P, in world space
uniform vec4 plane;         // (N_x, N_y, N_z, d): the plane N·x + d = 0

layout(location = 0) in vec3 vertexPosition;

// Formula (2), with N = plane.xyz and d = plane.w. GLSL's mat4(...) takes columns:
// column j lists M[0][j], M[1][j], M[2][j], M[3][j]. The last row is (-N, -d).
mat4 shadowMatrix(vec3 light, vec4 plane) {
  vec3 N = plane.xyz;
  float d = plane.w;
  float NdotL = dot(N, light);
  return mat4(
    NdotL + d - light.x * N.x, -light.y * N.x, -light.z * N.x, -N.x,
    -light.x * N.y, NdotL + d - light.y * N.y, -light.z * N.y, -N.y,
    -light.x * N.z, -light.y * N.z, NdotL + d - light.z * N.z, -N.z,
    -light.x * d, -light.y * d, -light.z * d, -d);
}

void main() {
  gl_Position = projectionMatrix * viewMatrix * shadowMatrix(lightPosition, plane) * modelMatrix * vec4(vertexPosition, 1.0);
}
