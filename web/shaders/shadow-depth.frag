#version 300 es
// Pass 1 writes no colour (gl.drawBuffers([gl.NONE])): the depth test alone
// fills the depth texture, so the fragment shader has nothing to do.

void main() {}
