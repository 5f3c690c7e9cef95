#version 300 es
// The mirror with its texture: each vertex also goes through the reflected
// camera, textureMatrix = B · P · V · R (B: clip space [-1, 1] to [0, 1]). A point
// of the mirror is its own reflection (R p = p), so it lands on the texel that the
// reflected camera saw through it.

uniform mat4 projectionMatrix;
uniform mat4 viewMatrix;
uniform mat4 modelMatrix;
uniform mat4 textureMatrix;

layout(location = 0) in vec3 vertexPosition;

out vec4 textureCoord; // not yet divided by w: textureProj does it per fragment

void main() {
  vec4 world = modelMatrix * vec4(vertexPosition, 1.0);
  textureCoord = textureMatrix * world;
  gl_Position = projectionMatrix * viewMatrix * world;
}
