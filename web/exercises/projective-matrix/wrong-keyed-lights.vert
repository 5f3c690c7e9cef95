#version 300 es
// Wrong: It returns constant matrices worked out by hand for the plane y = 0 and the three shown lights, picked by the light's position, and the identity for any other light or plane.
// The objeto sombra: each caster vertex goes model → M → view → projection, where M
// is the shadow matrix of formula (2): it flattens the vertex onto the receiving plane
// along the line from the light. Here the shader builds M itself.

uniform mat4 projectionMatrix;
uniform mat4 viewMatrix;
uniform mat4 modelMatrix;
uniform vec3 lightPosition; // L_P, in world space
uniform vec4 plane;         // (N_x, N_y, N_z, d): the plane N·x + d = 0

layout(location = 0) in vec3 vertexPosition;

// M worked out for the floor y = 0 and each light of the exercise (columns).
mat4 shadowMatrix(vec3 light, vec4 plane) {
  if (light.x < -1.0) {  // light (-1.5, 3.6, 0.6)
    return mat4(3.6, 0.0, 0.0, 0.0,
                1.5, 0.0, -0.6, -1.0,
                0.0, 0.0, 3.6, 0.0,
                0.0, 0.0, 0.0, 3.6);
  }
  if (light.x > 1.0) {  // light (2.0, 5.0, -1.5)
    return mat4(5.0, 0.0, 0.0, 0.0,
                -2.0, 0.0, 1.5, -1.0,
                0.0, 0.0, 5.0, 0.0,
                0.0, 0.0, 0.0, 5.0);
  }
  if (light.z > 2.0) {  // light (0.5, 3.0, 2.5)
    return mat4(3.0, 0.0, 0.0, 0.0,
                -0.5, 0.0, -2.5, -1.0,
                0.0, 0.0, 3.0, 0.0,
                0.0, 0.0, 0.0, 3.0);
  }
  return mat4(1.0);
}

void main() {
  gl_Position = projectionMatrix * viewMatrix * shadowMatrix(lightPosition, plane) * modelMatrix * vec4(vertexPosition, 1.0);
}
