// Depth as the light sees it, shared by shadow-map-view.frag, shadow-moments.frag and
// shadow-soft.glsl: a depth-buffer value (0 at the light's near plane, 1 at its far
// plane) back to the distance along the light's axis. A perspective (spot) depth
// buffer keeps a function of 1/z, not z: its values are far from proportional to
// distance, so the ratios and differences of depths that PCSS and VSM take are taken
// of these distances. An orthographic (directional) one is already linear.

uniform float near; // the light's planes
uniform float far;
uniform bool perspective;

float linearDepth(float depth) {
  return perspective ? near * far / (far - depth * (far - near)) : near + depth * (far - near);
}
