#version 300 es
precision highp float;
// view=ground-truth and view=error, one full-screen pass: the page's own visibility
// (grey, until the reference arrives), the server's area-light visibility, or the
// heat map |page − reference| (black 0, red, yellow, white at maxError).

const int VISIBILITY = 0, REFERENCE = 1, ERROR = 2;
uniform int mode;
uniform sampler2D visibility; // the page's (shadow-soft.glsl, visibilityOnly), alpha 0 where it sees no surface
uniform sampler2D reference;  // RGBA8, flipped on upload; alpha 0 where the ray tracer saw background
uniform vec4 viewport;        // the view's rectangle in the canvas
uniform float maxError;
uniform vec3 background;

out vec4 fragmentColor;

vec3 heat(float e) {
  float x = clamp(e / maxError, 0.0, 1.0) * 3.0;
  return clamp(vec3(x, x - 1.0, x - 2.0), 0.0, 1.0);
}

void main() {
  vec2 uv = (gl_FragCoord.xy - viewport.xy) / viewport.zw;
  vec4 page = texture(visibility, uv);
  vec4 truth = texture(reference, uv);
  float seen = mode == REFERENCE ? truth.a : page.a;
  if (seen < 0.5) {
    fragmentColor = vec4(background, 1.0);
    return;
  }
  vec3 colour = vec3(page.r);
  if (mode == REFERENCE) colour = truth.rgb;
  if (mode == ERROR) colour = truth.a > 0.5 ? heat(abs(page.r - truth.r)) : vec3(0.0, 0.3, 1.0); // blue: only the page sees a surface
  fragmentColor = vec4(colour, 1.0);
}
