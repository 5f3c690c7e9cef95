#version 300 es
precision highp float;
// Per-fragment Phong for the projective-shadows scene, with the light's visibility at
// each point worked out by a ray towards the light; the model itself (material, light,
// checkerboard) is in phong-light.glsl.

// #include "phong-light.glsl"

// In world coordinates: the point light, and the five casters. Each box is the lesson's
// cube (−0.5 to 0.5 on every axis) placed by its model matrix; the ball is its sphere
// (radius 0.5 about the origin) placed by its own.
uniform vec3 lightPosition;
uniform mat4 column;
uniform mat4 post;
uniform mat4 base;
uniform mat4 cube;
uniform mat4 ball;

in vec3 N;
in vec3 ec;
in vec3 worldPosition;

out vec4 fragmentColor;

// TODO: 0.0 when a caster stands between the point and the light (the segment from the
// point to lightPosition enters a box or the ball), 1.0 when nothing does.
float lightVisibility(vec3 point) {
  return 1.0;
}

void main() {
  vec3 tint = checkerTintAt(worldPosition);
  vec3 n = normalize(N);
  vec3 L = normalize(light.position - ec);
  vec3 V = normalize(-ec);
  float visibility = lightVisibility(worldPosition);
  fragmentColor = vec4(phong(n, L, V, material.Ka * tint, material.Kd * tint, visibility), material.alpha);
}
