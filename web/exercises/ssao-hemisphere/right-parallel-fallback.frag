#version 300 es
// Right: guards Gram–Schmidt where r is parallel to n (a surface seen edge-on), taking the view's z axis instead.
precision highp float;
// SSAO pass 2 with a hemisphere kernel (an open exercise): instead of neighbours in a
// screen-space disc, `samples` points in a hemisphere of `radius` world units above the
// pixel's point p, around its normal n, each found occluded or not by the depth of the
// surface seen where it projects. Out: the accessibility 1 − strength · occlusion.

// #include "ssao-position.glsl"

const int MAX_SAMPLES = 64;
// Sample vectors in the unit hemisphere around +z (z > 0), for a tangent space whose
// z axis is the normal: each of length 0.1 + 0.9 s², its s spread so that the first
// `samples` of them cover lengths from 0.1 to 1 for any count, denser near the centre.
const vec3 hemisphere[MAX_SAMPLES] = vec3[](
  vec3(-0.0852, 0.0514, 0.0110),
  vec3(-0.1196, -0.1787, 0.2531),
  vec3(0.1068, -0.0532, 0.1063),
  vec3(0.5463, -0.2166, 0.1874),
  vec3(0.0559, -0.0649, 0.0781),
  vec3(0.3136, -0.2380, 0.2387),
  vec3(-0.0967, 0.1262, 0.1688),
  vec3(-0.5826, 0.2965, 0.4637),
  vec3(0.0878, 0.0521, 0.0221),
  vec3(-0.3753, 0.0835, 0.0802),
  vec3(-0.1674, 0.0916, 0.0244),
  vec3(0.2937, 0.6362, 0.0829),
  vec3(-0.0122, -0.1336, 0.0078),
  vec3(0.1734, -0.3909, 0.3217),
  vec3(0.2329, -0.1236, 0.0896),
  vec3(0.0603, -0.8828, 0.1865),
  vec3(-0.0662, 0.0095, 0.0762),
  vec3(0.1254, -0.2942, 0.1687),
  vec3(-0.0652, 0.1372, 0.0872),
  vec3(-0.0369, 0.6547, 0.0781),
  vec3(-0.1154, 0.0057, 0.0456),
  vec3(-0.1091, 0.2387, 0.4219),
  vec3(-0.1799, 0.0737, 0.1640),
  vec3(0.7983, -0.2921, 0.0567),
  vec3(-0.0718, 0.0254, 0.0784),
  vec3(-0.3250, 0.0775, 0.2638),
  vec3(0.1038, -0.1724, 0.0642),
  vec3(0.6033, 0.2818, 0.3509),
  vec3(0.0257, 0.0579, 0.1318),
  vec3(-0.1263, -0.1342, 0.5448),
  vec3(-0.1877, 0.2169, 0.1019),
  vec3(0.2681, 0.3042, 0.8683),
  vec3(-0.0038, -0.0999, 0.0100),
  vec3(0.2549, -0.0765, 0.2220),
  vec3(-0.0150, 0.0329, 0.1633),
  vec3(-0.4874, -0.4094, 0.0489),
  vec3(-0.0704, 0.0202, 0.0948),
  vec3(0.3561, 0.2118, 0.2393),
  vec3(0.0240, 0.0448, 0.2375),
  vec3(-0.3549, -0.3401, 0.6644),
  vec3(0.0139, 0.1042, 0.0177),
  vec3(0.2693, 0.3026, 0.0567),
  vec3(-0.1887, -0.0493, 0.0510),
  vec3(0.2745, 0.6681, 0.0977),
  vec3(0.0317, 0.0753, 0.1137),
  vec3(-0.3438, -0.0251, 0.4348),
  vec3(-0.1712, 0.2308, 0.0473),
  vec3(-0.7923, 0.0611, 0.4852),
  vec3(0.0773, -0.0573, 0.0359),
  vec3(-0.1413, -0.2187, 0.2725),
  vec3(-0.0961, -0.1550, 0.0212),
  vec3(0.1502, -0.5219, 0.4138),
  vec3(0.0805, -0.0212, 0.0986),
  vec3(0.2317, -0.0784, 0.4541),
  vec3(-0.1441, -0.1742, 0.1405),
  vec3(0.4315, -0.7196, 0.2580),
  vec3(-0.0093, 0.0311, 0.1076),
  vec3(0.0318, 0.4278, 0.1098),
  vec3(-0.1373, 0.1574, 0.0734),
  vec3(0.4507, 0.3277, 0.5413),
  vec3(0.0478, -0.0341, 0.1411),
  vec3(-0.4821, -0.2485, 0.2464),
  vec3(-0.2935, 0.1195, 0.0265),
  vec3(0.5895, 0.6868, 0.3912)
);
// How far in front of a sample the surface seen there must be to occlude it: the depth
// buffer holds one depth per texel, and a surface's own samples would occlude it.
const float bias = 0.025;

uniform int samples;
uniform float radius;
uniform float strength;
uniform bool noise;
uniform sampler2D rotationNoise; // NOISE_SIZE² texels (ssao.js), REPEAT: (cos θ, sin θ) · 0.5 + 0.5

out vec4 accessibility;

void main() {
  vec2 uv = gl_FragCoord.xy / viewportSize;
  float centreDepth = texture(eyeDepth, uv).r;
  if (centreDepth == 0.0) { // background: nothing to occlude
    accessibility = vec4(1.0);
    return;
  }
  vec3 n = texture(normals, uv).xyz;
  vec3 p = eyePosition(uv, centreDepth);
  // The per-pixel random vector r, in the view's xy plane (one texel per pixel, tiled).
  vec2 tile = gl_FragCoord.xy / vec2(textureSize(rotationNoise, 0));
  vec3 rotation = vec3(noise ? texture(rotationNoise, tile).xy * 2.0 - 1.0 : vec2(1.0, 0.0), 0.0);

  // Seen edge-on, n lies in the view's xy plane and may be parallel to r: r less its part
  // along n is then (nearly) zero, and the view's z axis, perpendicular to such an n, is used.
  vec3 across = rotation - n * dot(rotation, n);
  if (dot(across, across) < 1e-6) across = vec3(0.0, 0.0, 1.0) - n * n.z;
  vec3 tangent = normalize(across);
  vec3 bitangent = cross(n, tangent);
  mat3 tbn = mat3(tangent, bitangent, n);

  float occluded = 0.0; // the occluded samples, each weighted by its range check
  for (int i = 0; i < MAX_SAMPLES; i++) {
    if (i >= samples) break;
    vec3 s = p + radius * (tbn * hemisphere[i]);
    vec2 seenAt = 0.5 + 0.5 * projectionScale * s.xy / -s.z;
    float surfaceDepth = texture(eyeDepth, seenAt).r;
    if (surfaceDepth == 0.0) continue; // the background occludes nothing
    float rangeCheck = smoothstep(0.0, 1.0, radius / abs(centreDepth - surfaceDepth));
    if (surfaceDepth <= -s.z - bias) occluded += rangeCheck;
  }
  float occlusion = occluded / float(samples);
  accessibility = vec4(vec3(clamp(1.0 - strength * occlusion, 0.0, 1.0)), 1.0);
}
