#version 300 es
// Wrong: It leaves d out everywhere, as if the plane went through the origin, so a raised or lowered floor gets the shadow of the parallel plane through the origin.
// The objeto sombra: each caster vertex goes model → M → view → projection, where M
// is the shadow matrix of formula (2): it flattens the vertex onto the receiving plane
// along the line from the light. Here the shader builds M itself.

uniform mat4 projectionMatrix;
uniform mat4 viewMatrix;
uniform mat4 modelMatrix;
uniform vec3 lightPosition; // L_P, in world space
uniform vec4 plane;         // (N_x, N_y, N_z, d): the plane N·x + d = 0

layout(location = 0) in vec3 vertexPosition;

// Formula (2). The plane is N·x = 0 here, so only N is needed.
mat4 shadowMatrix(vec3 light, vec4 plane) {
  vec3 N = plane.xyz;
  float NdotL = dot(N, light);
  return mat4(
    NdotL - light.x * N.x, -light.y * N.x, -light.z * N.x, -N.x,
    -light.x * N.y, NdotL - light.y * N.y, -light.z * N.y, -N.y,
    -light.x * N.z, -light.y * N.z, NdotL - light.z * N.z, -N.z,
    0.0, 0.0, 0.0, NdotL);
}

void main() {
  gl_Position = projectionMatrix * viewMatrix * shadowMatrix(lightPosition, plane) * modelMatrix * vec4(vertexPosition, 1.0);
}
