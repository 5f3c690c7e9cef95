// Pass 2 with soft shadows from a square light of side lightSize: softness = pcss
// (Fernando 2005) or vsm (Donnelly and Lauritzen 2006). With visibilityOnly it writes
// the visibility itself, of any of the three filters (pcf too), for view=error.
// Included by shadow-soft-pcf.frag, shadow-soft-pcss.frag and shadow-soft-vsm.frag,
// each of which defines SOFTNESS: one program per mode, so that each compiles only its
// own filter (SwiftShader ran PCSS 1.3 times slower in one shader choosing on a uniform).

// #include "phong-light.glsl"
// #include "shadow-light-depth.glsl"
// #include "shadow-frustum.glsl"

const int PCF = 0, PCSS = 1, VSM = 2;
const int softness = SOFTNESS;
uniform bool visibilityOnly; // grey = visibility, 0 on faces turned away from the light (as the reference)

uniform highp sampler2DShadow shadowMap; // COMPARE_REF_TO_TEXTURE with LEQUAL: PCF's lookups
uniform highp sampler2D shadowDepth;     // the same texture through a sampler with COMPARE_MODE NONE: the stored depths
uniform float texel; // 1 / mapSize
uniform int pcfRadius;
uniform float bias;
uniform float slopeBias;
uniform bool directional;
uniform vec3 towardsLight; // eye space

// PCSS: two seeded Poisson discs in the unit disc, turned at every pixel by the tiled
// rotation texture (core/rotationNoise.js, as SSAO turns its kernel). 8 and 16 taps:
// twice as many lower the error along the penumbrae by less than 0.01 (README).
const int BLOCKER_TAPS = 8;
const int FILTER_TAPS = 16;
uniform vec2 blockerDisc[BLOCKER_TAPS];
uniform vec2 filterDisc[FILTER_TAPS];
uniform sampler2D rotationNoise; // (cos θ, sin θ) · 0.5 + 0.5, REPEAT
uniform float lightSize;     // the square light's side, world units
uniform float lightDistance; // directional: from the light's position to its target
uniform float mapScale;      // P_L[0][0] / 2: texture units per world unit at distance 1 (spot) or anywhere (directional)
uniform float nearestOccluder; // the depth of the scene's point nearest to the light (no blocker is nearer)

// VSM: the blurred moments (d, d²), d from 0 at the near plane to 1 at the far plane.
uniform sampler2D moments;
uniform float minVariance;
uniform float bleedReduction;

in vec3 N;
in vec3 ec;
in vec3 worldPosition;
in vec4 shadowCoord;

out vec4 fragmentColor;

const float MAX_SLOPE = 20.0;

// Texture units that one world unit across the light's view covers at distance z.
float mapUnits(float z) {
  return perspective ? mapScale / z : mapScale;
}

// The receiver plane (Isidoro 2006): how the stored depth of this fragment's own
// triangle changes with u and v, from the screen derivatives of (u, v, depth). A
// lookup at offset o then compares with reference + gradient · o, so that a wide
// kernel does not find the receiver's own plane in front of it.
vec2 depthGradient(vec3 s) {
  vec3 dx = dFdx(s);
  vec3 dy = dFdy(s);
  float det = dx.x * dy.y - dx.y * dy.x;
  return abs(det) < 1e-12 ? vec2(0.0) : vec2(dy.y * dx.z - dx.y * dy.z, dx.x * dy.z - dy.x * dx.z) / det;
}

mat2 pixelTurn() {
  vec2 r = texture(rotationNoise, gl_FragCoord.xy / vec2(textureSize(rotationNoise, 0))).xy * 2.0 - 1.0;
  return mat2(r.x, r.y, -r.y, r.x);
}

// softness=pcf for the visibility view: shadow-lit.frag's (2 pcfRadius + 1)² grid.
float gridVisibility(vec3 s, float reference) {
  int side = 2 * pcfRadius + 1;
  float lit = 0.0;
  for (int i = 0; i < side * side; i++) {
    vec2 offset = vec2(i % side - pcfRadius, i / side - pcfRadius) * texel;
    lit += texture(shadowMap, vec3(s.xy + offset, reference));
  }
  return lit / float(side * side);
}

float pcssVisibility(vec3 s, float reference, vec2 gradient) {
  mat2 turn = pixelTurn();
  float receiver = linearDepth(s.z);
  // 1. Blocker search: where the cone from the receiver to the light crosses the
  // map, widest at the nearest occluder's depth z_n: radius (l/2) (z_r − z_n) / z_r
  // there (directional: (l/2) (z_r − z_n) / D, the light's angle l / D).
  float reach = 0.5 * lightSize * max(receiver - nearestOccluder, 0.0) / (directional ? lightDistance : receiver);
  float searchRadius = reach * mapUnits(nearestOccluder);
  float blockers = 0.0;
  float blockerSum = 0.0;
  for (int i = 0; i < BLOCKER_TAPS; i++) {
    vec2 offset = turn * blockerDisc[i] * searchRadius;
    float stored = texture(shadowDepth, s.xy + offset).r;
    // 1 for a blocker: a step, not an if, since a branch in a loop costs SwiftShader more than the lookup.
    float blocks = 1.0 - step(reference + dot(gradient, offset), stored);
    blockers += blocks;
    blockerSum += blocks * stored;
  }
  // The blockers' mean stored depth, made linear once (not at every tap): a spot
  // light's stored depth is affine in 1 / z, so this is their depths' harmonic mean.
  float blocker = linearDepth(blockerSum / max(blockers, 1.0));
  // 2. The penumbra's width at the receiver, by similar triangles: w = (z_r − z_b) l / z_b
  // (directional: (z_r − z_b) l / D).
  float penumbra = (receiver - blocker) * lightSize / (directional ? lightDistance : blocker);
  // 3. PCF over a disc of diameter w at the receiver (never under a texel).
  float filterRadius = max(0.5 * penumbra * mapUnits(receiver), texel);
  // No blocker: nothing between the receiver and the light, and no lookup (a loop
  // that no pixel of a quad enters costs nothing; an early return would cost more).
  float lit = 0.0;
  int taps = blockers == 0.0 ? 0 : FILTER_TAPS;
  for (int i = 0; i < taps; i++) {
    vec2 offset = turn * filterDisc[i] * filterRadius;
    lit += texture(shadowMap, vec3(s.xy + offset, reference + dot(gradient, offset)));
  }
  return blockers == 0.0 ? 1.0 : lit / float(FILTER_TAPS);
}

// Chebyshev's one-sided bound: P(depth ≥ t) ≤ σ² / (σ² + (t − μ)²) for t > μ, with a
// minimum variance (a flat lit surface has σ² ≈ 0 and would shadow itself), then the
// light-bleeding reduction: what is under bleedReduction becomes shadow.
float vsmVisibility(vec3 s) {
  float t = (linearDepth(s.z) - near) / (far - near);
  vec2 m = texture(moments, s.xy).rg;
  if (t <= m.x) return 1.0;
  float variance = max(m.y - m.x * m.x, minVariance);
  float d = t - m.x;
  float pMax = variance / (variance + d * d);
  return clamp((pMax - bleedReduction) / (1.0 - bleedReduction), 0.0, 1.0);
}

void main() {
  vec3 n = normalize(N);
  vec3 L = directional ? towardsLight : normalize(light.position - ec);
  vec3 s = shadowCoord.xyz / shadowCoord.w;
  vec2 gradient = depthGradient(s); // derivatives: outside any branch
  float cosTheta = max(dot(n, L), 1e-4);
  float reference = s.z - bias - slopeBias * min(sqrt(1.0 - cosTheta * cosTheta) / cosTheta, MAX_SLOPE);
  float visibility = 1.0;
  if (dot(n, L) <= 0.0) visibility = visibilityOnly ? 0.0 : 1.0; // no direct light to attenuate
  else if (!seenByTheLight(shadowCoord)) visibility = 1.0; // nothing in the map out there
  else if (softness == PCSS) visibility = pcssVisibility(s, reference, gradient);
  else if (softness == VSM) visibility = vsmVisibility(s);
  else visibility = gridVisibility(s, reference);
  vec3 tint = checkerTintAt(worldPosition);
  vec3 shaded = phong(n, L, normalize(-ec), material.Ka * tint, material.Kd * tint, visibility);
  fragmentColor = vec4(visibilityOnly ? vec3(visibility) : shaded, 1.0);
}
