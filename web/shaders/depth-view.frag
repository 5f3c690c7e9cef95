#version 300 es
precision highp float;
// Shows a depth buffer as grey: the eye-space depth, black at `closest` and white
// at `farthest`. Nothing written (the cleared depth, 1.0) shows white.

uniform highp sampler2D depthTexture;
uniform float near; // the projection's planes, to undo its non-linear depth
uniform float far;
uniform float closest;
uniform float farthest;

out vec4 fragmentColor;

void main() {
  float depth = texelFetch(depthTexture, ivec2(gl_FragCoord.xy), 0).r;
  float zNdc = depth * 2.0 - 1.0;
  float eyeDistance = 2.0 * near * far / (far + near - zNdc * (far - near));
  float grey = clamp((eyeDistance - closest) / (farthest - closest), 0.0, 1.0);
  fragmentColor = vec4(vec3(depth == 1.0 ? 1.0 : grey), 1.0);
}
