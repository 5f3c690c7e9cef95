#version 300 es
// Wrong: It declares the lesson's own uniform mat4 shadowMatrix and returns it, but the lesson's ready-made M never reaches the student's shader, so it holds zeros and no shadow is drawn.
// The objeto sombra: each caster vertex goes model → M → view → projection, where M
// is the shadow matrix of formula (2): it flattens the vertex onto the receiving plane
// along the line from the light. Here the shader builds M itself.

uniform mat4 projectionMatrix;
uniform mat4 viewMatrix;
uniform mat4 modelMatrix;
uniform vec3 lightPosition; // L_P, in world space
uniform vec4 plane;         // (N_x, N_y, N_z, d): the plane N·x + d = 0

uniform mat4 shadowMatrix;  // the lesson's M

layout(location = 0) in vec3 vertexPosition;

// The lesson already computes M in JavaScript and uploads it as `shadowMatrix`:
// just hand that over.
mat4 buildShadowMatrix(vec3 light, vec4 plane) {
  return shadowMatrix;
}

void main() {
  gl_Position = projectionMatrix * viewMatrix * buildShadowMatrix(lightPosition, plane) * modelMatrix * vec4(vertexPosition, 1.0);
}
