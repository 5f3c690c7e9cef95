#version 300 es
precision highp float;
// SSAO pass 4: the course's Phong, with its constant ambient term attenuated by
// the smoothed accessibility of this pixel (read from pass 3's texture).

// #include "phong-light.glsl"

uniform sampler2D occlusion;
uniform vec4 viewport; // the texture covers this view only

in vec3 N;
in vec3 ec;
in vec3 worldPosition;

out vec4 fragmentColor;

void main() {
  float accessibility = texture(occlusion, (gl_FragCoord.xy - viewport.xy) / viewport.zw).r;
  vec3 n = normalize(N);
  vec3 L = normalize(light.position - ec);
  vec3 V = normalize(-ec);
  vec3 ambient = accessibility * material.Ka * light.La;
  fragmentColor = vec4(ambient + phongDirect(n, L, V, material.Kd), material.alpha);
}
