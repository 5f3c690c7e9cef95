#version 300 es
precision mediump float;
// One colour for every fragment: the stencil view paints each stencil value with it.

uniform vec3 colour;

out vec4 fragmentColor;

void main() {
  fragmentColor = vec4(colour, 1.0);
}
