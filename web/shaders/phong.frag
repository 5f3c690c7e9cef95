#version 300 es
precision highp float;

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

in vec3 N;
in vec3 ec;
in vec3 worldPosition;

out vec4 fragmentColor;

vec3 phong(vec3 n, vec3 L, vec3 V, vec3 Ka, vec3 Kd) {
  vec3 ambient = Ka * light.La;
  float NdotL = max(dot(n, L), 0.0);
  vec3 diffuse = Kd * light.Ld * NdotL;
  vec3 specular = vec3(0.0);
  if (NdotL > 0.0) {
    vec3 R = reflect(-L, n);
    specular = material.Ks * light.Ls * pow(max(dot(R, V), 0.0), material.shininess);
  }
  return ambient + diffuse + specular;
}

void main() {
  vec2 cell = floor(worldPosition.xz / checkerSize);
  vec3 tint = mod(cell.x + cell.y, 2.0) == 1.0 ? checkerTint : vec3(1.0);
  vec3 n = normalize(N);
  vec3 L = normalize(light.position - ec);
  vec3 V = normalize(-ec);
  fragmentColor = vec4(phong(n, L, V, material.Ka * tint, material.Kd * tint), material.alpha);
}
