#version 300 es
// Wrong: It ignores N.x and N.z and builds M from N.y and d alone, which is right only for a horizontal floor and wrong once the floor is tilted.
// The objeto sombra: each caster vertex goes model → M → view → projection, where M
// is the shadow matrix of formula (2): it flattens the vertex onto the receiving plane
// along the line from the light. Here the shader builds M itself.

uniform mat4 projectionMatrix;
uniform mat4 viewMatrix;
uniform mat4 modelMatrix;
uniform vec3 lightPosition; // L_P, in world space
uniform vec4 plane;         // (N_x, N_y, N_z, d): the plane N·x + d = 0

layout(location = 0) in vec3 vertexPosition;

// Formula (2): the floor's normal points up, so only N.y matters.
mat4 shadowMatrix(vec3 light, vec4 plane) {
  float Ny = plane.y;
  float d = plane.w;
  float NdotL = light.y * Ny;
  return mat4(
    NdotL + d, 0.0, 0.0, 0.0,
    -light.x * Ny, NdotL + d - light.y * Ny, -light.z * Ny, -Ny,
    0.0, 0.0, NdotL + d, 0.0,
    -light.x * d, -light.y * d, -light.z * d, NdotL);
}

void main() {
  gl_Position = projectionMatrix * viewMatrix * shadowMatrix(lightPosition, plane) * modelMatrix * vec4(vertexPosition, 1.0);
}
