#version 300 es
// Right: adds the weights up as it goes and divides by that sum, which is (r + 1)⁴.
precision highp float;
// Pass 2: the course's Phong with the light attenuated by the shadow map.

// #include "phong-light.glsl"
// #include "shadow-frustum.glsl"

uniform highp sampler2DShadow shadowMap; // COMPARE_REF_TO_TEXTURE with LEQUAL
uniform float texel; // 1 / mapSize: one texel in texture coordinates
uniform int pcfRadius; // the PCF kernel is (2 pcfRadius + 1)² lookups; 0 is one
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

// Percentage-closer filtering: the share of the kernel's texels whose depth is not
// nearer to the light than this fragment's (each lookup answers 1 or 0, or a 2×2
// blend of answers with LINEAR filtering). textureProj divides by w, so the
// whole-texel offsets are multiplied by w first (textureProjOffset would need
// constant offsets).
float lightVisibility(float depthBias) {
  vec4 coord = shadowCoord;
  coord.z -= depthBias * coord.w; // the reference depth moves towards the light
  float lit = 0.0;
  float total = 0.0;
  for (int y = -pcfRadius; y <= pcfRadius; y++) {
    for (int x = -pcfRadius; x <= pcfRadius; x++) {
      float weight = float(pcfRadius + 1 - abs(x)) * float(pcfRadius + 1 - abs(y));
      lit += weight * textureProj(shadowMap, coord + vec4(vec2(x, y) * texel * coord.w, 0.0, 0.0));
      total += weight;
    }
  }
  return lit / total;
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
