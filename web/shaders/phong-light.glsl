// The course's Phong model, shared by phong.frag, shadow-lit.frag, mirror-reflected.frag
// and ssao-lit.frag through `// #include "phong-light.glsl"` (web/js/core/program.js
// pastes it in at load).

struct Material {
  vec3 Ka, Kd, Ks;
  float shininess;
  float alpha; // 1 opaque, 0 invisible: blending reads it from fragmentColor.a
};

struct Light {
  vec3 La, Ld, Ls;
  vec3 position; // in eye space
};

uniform Material material;
uniform Light light;
// The checkerboard floor: cells of checkerSize world units, odd cells tinted.
// Objects that are not a checkerboard use a white tint.
uniform vec3 checkerTint;
uniform float checkerSize;

vec3 checkerTintAt(vec3 worldPosition) {
  vec2 cell = floor(worldPosition.xz / checkerSize);
  return mod(cell.x + cell.y, 2.0) == 1.0 ? checkerTint : vec3(1.0);
}

// The light that comes straight from the source: diffuse and specular.
vec3 phongDirect(vec3 n, vec3 L, vec3 V, vec3 Kd) {
  float NdotL = max(dot(n, L), 0.0);
  vec3 diffuse = Kd * light.Ld * NdotL;
  vec3 specular = vec3(0.0);
  if (NdotL > 0.0) {
    vec3 R = reflect(-L, n);
    specular = material.Ks * light.Ls * pow(max(dot(R, V), 0.0), material.shininess);
  }
  return diffuse + specular;
}

// visibility in [0, 1] is how much of the light reaches the point (a shadow's
// attenuation): it scales diffuse and specular; the ambient term is never shadowed
// (the SSAO lesson attenuates it instead, with its own accessibility).
vec3 phong(vec3 n, vec3 L, vec3 V, vec3 Ka, vec3 Kd, float visibility) {
  return Ka * light.La + visibility * phongDirect(n, L, V, Kd);
}
