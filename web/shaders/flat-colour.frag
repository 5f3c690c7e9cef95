#version 300 es
precision mediump float;
// One colour for every fragment, alpha included: the stencil view paints each stencil
// value with it (alpha 1), the projective shadow is a flat dark colour blended over
// the floor with its alpha.

uniform vec4 colour;

out vec4 fragmentColor;

void main() {
  fragmentColor = colour;
}
