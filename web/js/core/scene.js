// What the lessons' scenes share: the background, the matte material and the model
// matrix that places one of the course's unit shapes.
import { mat4 } from "gl-matrix";

export const BACKGROUND = [0.16, 0.18, 0.22];

// Phong's material of one colour, ambient and diffuse alike, with a grey highlight.
export const matte = (r, g, b, specular = 0.3, shininess = 16) => ({
  ambient: [r, g, b],
  diffuse: [r, g, b],
  specular: [specular, specular, specular],
  shininess,
  alpha: 1,
});

// model = T(translation) · Ry(yawDegrees) · Rx(pitchDegrees) · S(scale): the shape
// scaled, tipped about x, turned about y (the vertical), then moved into place.
export function placed(translation, scale, { yawDegrees = 0, pitchDegrees = 0 } = {}) {
  const model = mat4.fromTranslation(mat4.create(), translation);
  mat4.rotateY(model, model, (yawDegrees * Math.PI) / 180);
  mat4.rotateX(model, model, (pitchDegrees * Math.PI) / 180);
  return mat4.scale(model, model, scale);
}
