// Matrices the lessons write as the lecture does, and the one they share.

// B: clip space [-1, 1] to texture space [0, 1] (column-major, like gl-matrix).
export const BIAS_MATRIX = [0.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 0.5, 0, 0.5, 0.5, 0.5, 1];

// A 4×4 matrix written row by row, as the lecture writes it, in gl-matrix's
// column-major order: rows[row][column] goes to m[4 * column + row].
export function fromRows(rows) {
  const m = new Float32Array(16);
  for (let row = 0; row < 4; row++) for (let column = 0; column < 4; column++) m[4 * column + row] = rows[row][column];
  return m;
}
