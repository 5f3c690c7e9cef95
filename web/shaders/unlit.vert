#version 300 es
// An ordinary object in one flat colour (with flat-colour.frag): the light's marker,
// a mirror's pane. Model → view → projection, no lighting.

uniform mat4 projectionMatrix;
uniform mat4 viewMatrix;
uniform mat4 modelMatrix;

layout(location = 0) in vec3 vertexPosition;

void main() {
  gl_Position = projectionMatrix * viewMatrix * modelMatrix * vec4(vertexPosition, 1.0);
}
