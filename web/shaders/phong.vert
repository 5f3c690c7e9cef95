#version 300 es
// Per-fragment Phong: the vertex shader only moves things to eye space.

uniform mat4 projectionMatrix;
uniform mat4 modelViewMatrix;
uniform mat4 modelMatrix;
uniform mat3 normalMatrix;

layout(location = 0) in vec3 vertexPosition;
layout(location = 1) in vec3 vertexNormal;

out vec3 N;
out vec3 ec;
out vec3 worldPosition;

void main() {
  vec4 eyePosition = modelViewMatrix * vec4(vertexPosition, 1.0);
  N = normalMatrix * vertexNormal;
  ec = eyePosition.xyz;
  worldPosition = (modelMatrix * vec4(vertexPosition, 1.0)).xyz;
  gl_Position = projectionMatrix * eyePosition;
}
