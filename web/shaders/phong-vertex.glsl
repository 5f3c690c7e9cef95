// The vertex half of the course's per-fragment Phong, shared by phong.vert and
// shadow-lit.vert: it only moves things to eye space (and keeps the world position
// for the checkerboard).

uniform mat4 projectionMatrix;
uniform mat4 modelViewMatrix;
uniform mat4 modelMatrix;
uniform mat3 normalMatrix;

layout(location = 0) in vec3 vertexPosition;
layout(location = 1) in vec3 vertexNormal;

out vec3 N;
out vec3 ec;
out vec3 worldPosition;

// Sets N, ec and worldPosition; returns the clip-space position.
vec4 phongVertex() {
  vec4 eyePosition = modelViewMatrix * vec4(vertexPosition, 1.0);
  N = normalMatrix * vertexNormal;
  ec = eyePosition.xyz;
  worldPosition = (modelMatrix * vec4(vertexPosition, 1.0)).xyz;
  return projectionMatrix * eyePosition;
}
