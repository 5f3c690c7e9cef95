#version 300 es
precision highp float;
// The reflection texture, projected, under the mirror's own tint: the over
// operator with alpha = mirrorAlpha, done here because the mirror is one opaque
// draw in this method.

uniform sampler2D reflectionTexture;
uniform vec3 tint;
uniform float mirrorAlpha;

in vec4 textureCoord;

out vec4 fragmentColor;

void main() {
  vec3 reflected = textureProj(reflectionTexture, textureCoord).rgb;
  fragmentColor = vec4(mix(reflected, tint, mirrorAlpha), 1.0);
}
