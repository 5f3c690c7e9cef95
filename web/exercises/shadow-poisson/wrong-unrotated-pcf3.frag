#version 300 es
// Wrong: turns the disc by the pixel's angle except when pcfRadius is 1 (PCF 3), where the taps stay unrotated and the shadow's edge shows the disc's own pattern.
precision highp float;
// Shadow mapping, pass 2: the course's Phong with the light attenuated by the shadow map,
// filtered over a Poisson disc that turns from pixel to pixel.

// #include "phong-light.glsl"
// #include "shadow-frustum.glsl"

uniform highp sampler2DShadow shadowMap; // COMPARE_REF_TO_TEXTURE with LEQUAL
uniform float texel; // 1 / mapSize: one texel in texture coordinates
uniform int pcfRadius; // here the disc's radius, in texels
uniform float bias; // constant, in depth-texture units
uniform float slopeBias; // times tan θ, θ the angle between N and L
uniform bool directional; // then the light comes from towardsLight everywhere
uniform vec3 towardsLight; // eye space

in vec3 N;
in vec3 ec;
in vec3 worldPosition;
in vec4 shadowCoord;

out vec4 fragmentColor;

// tan θ grows without bound at grazing light: past this the bias stops growing.
const float MAX_SLOPE = 20.0;

// The kernel: 16 points of the unit disc, no two closer than 0.4 (a Poisson disc).
const int DISC_TAPS = 16;
const vec2 POISSON_DISC[DISC_TAPS] = vec2[DISC_TAPS](
  vec2(-0.627, -0.228), vec2(-0.114, -0.145), vec2(-0.579, -0.738), vec2(-0.225, -0.533),
  vec2(-0.026, -0.934), vec2(0.178, -0.471), vec2(0.609, -0.618), vec2(0.881, -0.200),
  vec2(0.327, 0.071), vec2(0.950, 0.281), vec2(0.551, 0.731), vec2(0.057, 0.924),
  vec2(-0.046, 0.497), vec2(-0.421, 0.811), vec2(-0.657, 0.440), vec2(-0.881, 0.103)
);

// The disc's angle at a pixel, in [0, 2π): interleaved gradient noise (Jimenez, 2014) of
// its window coordinates, so that neighbouring pixels use differently turned discs.
float pixelAngle(vec2 pixel) {
  return 6.2831853 * fract(52.9829189 * fract(dot(pixel, vec2(0.06711056, 0.00583715))));
}

// Percentage-closer filtering over the Poisson disc, turned by the pixel's angle and
// scaled to pcfRadius texels: the mean of its DISC_TAPS lookups.
float lightVisibility(float depthBias) {
  vec4 reference = shadowCoord;
  reference.z -= depthBias * reference.w; // towards the light: no acne
  float angle = pcfRadius == 1 ? 0.0 : pixelAngle(gl_FragCoord.xy);
  mat2 turn = mat2(cos(angle), sin(angle), -sin(angle), cos(angle)); // columns: counter-clockwise
  float spread = float(pcfRadius) * texel * reference.w; // texels, times w for textureProj
  float reached = 0.0;
  for (int i = 0; i < DISC_TAPS; i++) {
    vec2 offset = turn * POISSON_DISC[i] * spread;
    reached += textureProj(shadowMap, reference + vec4(offset, 0.0, 0.0));
  }
  return reached / float(DISC_TAPS);
}

void main() {
  vec3 n = normalize(N);
  vec3 L = directional ? towardsLight : normalize(light.position - ec);
  float cosTheta = max(dot(n, L), 1e-4);
  float tanTheta = min(sqrt(1.0 - cosTheta * cosTheta) / cosTheta, MAX_SLOPE);
  // A face turned away from the light gets no diffuse or specular to attenuate, and one
  // outside the light's frustum is lit: neither needs a lookup (min and mag filters are
  // equal and there are no mipmaps, so the lookups may sit in this branch).
  bool lookUp = dot(n, L) > 0.0 && seenByTheLight(shadowCoord);
  float visibility = lookUp ? lightVisibility(bias + slopeBias * tanTheta) : 1.0;
  vec3 tint = checkerTintAt(worldPosition);
  fragmentColor = vec4(phong(n, L, normalize(-ec), material.Ka * tint, material.Kd * tint, visibility), 1.0);
}
