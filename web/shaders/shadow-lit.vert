#version 300 es
// Pass 2: phong.vert's work, plus each vertex taken to the shadow map's texture
// space: shadowMapMatrix = B · P_light · V_light, B the bias matrix (scale 0.5,
// offset 0.5) from clip space [-1, 1] to [0, 1].

// #include "phong-vertex.glsl"

uniform mat4 shadowMapMatrix;

out vec4 shadowCoord; // not yet divided by w: textureProj does the perspective division

void main() {
  gl_Position = phongVertex();
  shadowCoord = shadowMapMatrix * modelMatrix * vec4(vertexPosition, 1.0);
}
