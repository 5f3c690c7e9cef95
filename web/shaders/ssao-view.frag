#version 300 es
precision highp float;
// SSAO's buffer views, one full-screen pass: the G-buffer's normals or depth, an
// occlusion texture as grey, the ray-traced reference, or the error heat map
// |SSAO − reference| (black 0, red, yellow, white at maxError).

const int NORMALS = 0, DEPTH = 1, OCCLUSION = 2, REFERENCE = 3, ERROR = 4;
uniform int mode;
uniform sampler2D normals;
uniform highp sampler2D eyeDepth;
uniform sampler2D occlusion;
uniform sampler2D reference; // RGBA8, flipped on upload; alpha 0 where the ray tracer saw background
uniform vec4 viewport;       // the view's rectangle in the canvas
uniform vec2 depthRange;     // eye depths shown black .. white
uniform float maxError;
uniform vec3 background;

out vec4 fragmentColor;

vec3 heat(float e) {
  float x = clamp(e / maxError, 0.0, 1.0) * 3.0;
  return clamp(vec3(x, x - 1.0, x - 2.0), 0.0, 1.0);
}

void main() {
  // The buffers may be smaller than the view (aoResolution=half): the G-buffer is
  // read NEAREST, the occlusion LINEAR, as the lighting pass reads it.
  vec2 uv = (gl_FragCoord.xy - viewport.xy) / viewport.zw;
  vec3 normal = texture(normals, uv).xyz;
  float depth = texture(eyeDepth, uv).r;
  vec4 truth = texture(reference, uv);
  bool surface = mode == REFERENCE ? truth.a > 0.5 : depth > 0.0;
  if (!surface) {
    fragmentColor = vec4(background, 1.0);
    return;
  }
  float ao = texture(occlusion, uv).r;
  vec3 colour;
  if (mode == NORMALS) colour = normal * 0.5 + 0.5;
  else if (mode == DEPTH) colour = vec3(clamp((depth - depthRange.x) / (depthRange.y - depthRange.x), 0.0, 1.0));
  else if (mode == OCCLUSION) colour = vec3(ao);
  else if (mode == REFERENCE) colour = truth.rgb;
  else colour = truth.a > 0.5 ? heat(abs(ao - truth.r)) : vec3(0.0, 0.3, 1.0); // blue: only SSAO sees a surface
  fragmentColor = vec4(colour, 1.0);
}
