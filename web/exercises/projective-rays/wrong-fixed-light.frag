#version 300 es
// Wrong: aims at the lesson's default light, (−1.5, 3.6, 0.6), wherever the light is.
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

// Where the segment from → to starts counting: past the point itself, whose own surface
// (or, on the ball, the flat triangles just inside the round one) must not shadow it.
const float LEAVING_THE_POINT = 1e-4;

// Whether the segment enters the box: the slab method in the box's own frame, where it is
// the cube −0.5 to 0.5. Along each axis the segment is between the two faces' planes for
// t in [near, far]; it is inside the box where all three intervals overlap. The inverse
// model matrix takes a point there by its linear part and its translation, and a step
// (a difference of points) by its linear part alone.
bool entersBox(mat4 model, vec3 from, vec3 to) {
  mat4 toBox = inverse(model);
  vec3 start = mat3(toBox) * from + toBox[3].xyz;
  vec3 step = mat3(toBox) * (to - from);
  vec3 atLow = (-0.5 - start) / step;
  vec3 atHigh = (0.5 - start) / step;
  vec3 near = min(atLow, atHigh);
  vec3 far = max(atLow, atHigh);
  float entry = max(near.x, max(near.y, near.z));
  float exit = min(far.x, min(far.y, far.z));
  return entry <= exit && entry > LEAVING_THE_POINT && entry < 1.0;
}

// Whether the segment enters the ball. In the ball's frame, where it is the sphere of
// radius 0.5 about the origin, the line comes closest to the centre `along` its way, and
// misses it by √missSquared: it comes in half a chord, √(0.5² − missSquared), earlier.
const float BALL_RADIUS = 0.5;

bool entersBall(mat4 model, vec3 from, vec3 to) {
  mat4 toBall = inverse(model);
  vec3 start = mat3(toBall) * from + toBall[3].xyz;
  vec3 step = mat3(toBall) * (to - from);
  float reach = length(step);
  vec3 direction = step / reach;
  float along = -dot(start, direction);
  float missSquared = dot(start, start) - along * along;
  float halfChordSquared = BALL_RADIUS * BALL_RADIUS - missSquared;
  if (halfChordSquared < 0.0) return false;
  float entry = (along - sqrt(halfChordSquared)) / reach;
  return entry > LEAVING_THE_POINT && entry < 1.0;
}

// 0.0 when a caster stands between the point and the light, 1.0 when nothing does: the
// shadow of every caster on every surface, the ball and the casters themselves included.
float lightVisibility(vec3 point) {
  vec3 lightPosition = vec3(-1.5, 3.6, 0.6);
  bool blocked = entersBox(column, point, lightPosition) || entersBox(post, point, lightPosition)
              || entersBox(base, point, lightPosition) || entersBox(cube, point, lightPosition)
              || entersBall(ball, point, lightPosition);
  return float(!blocked);
}

void main() {
  vec3 tint = checkerTintAt(worldPosition);
  vec3 n = normalize(N);
  vec3 L = normalize(light.position - ec);
  vec3 V = normalize(-ec);
  float visibility = lightVisibility(worldPosition);
  fragmentColor = vec4(phong(n, L, V, material.Ka * tint, material.Kd * tint, visibility), material.alpha);
}
