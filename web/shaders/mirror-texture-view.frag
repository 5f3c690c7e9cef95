#version 300 es
precision highp float;
// view=mirror-texture: the reflection texture itself over the whole viewport (what
// the reflected camera saw, left and right swapped like in any mirror).

uniform sampler2D reflectionTexture;
uniform vec4 viewport; // x, y, width, height in pixels

out vec4 fragmentColor;

void main() {
  vec2 uv = (gl_FragCoord.xy - viewport.xy) / viewport.zw;
  fragmentColor = vec4(texture(reflectionTexture, uv).rgb, 1.0);
}
