#version 300 es
// Only the position, taken to clip space by one matrix: the depth pass
// (P_light · V_light · M: nothing else matters to the shadow map) and the flat
// light marker and frustum lines (P · V · M).

uniform mat4 clipMatrix;

layout(location = 0) in vec3 vertexPosition;

void main() {
  gl_Position = clipMatrix * vec4(vertexPosition, 1.0);
}
