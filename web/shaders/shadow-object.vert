#version 300 es
// The objeto sombra: each caster vertex goes model → M → view → projection. M (the
// shadow matrix of formula (2)) flattens it onto the receiving plane along the line
// from the light; its w is no longer 1, and the perspective division undoes that.
// With M = identity the same shader draws an ordinary unlit object (the light marker).

uniform mat4 projectionMatrix;
uniform mat4 viewMatrix;
uniform mat4 shadowMatrix;
uniform mat4 modelMatrix;

layout(location = 0) in vec3 vertexPosition;

void main() {
  gl_Position = projectionMatrix * viewMatrix * shadowMatrix * modelMatrix * vec4(vertexPosition, 1.0);
}
