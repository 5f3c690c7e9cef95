// The entries of a column-major 4×4 matrix (gl-matrix's order) as the values
// %r0c0% … %r3c3% of a live formula (server/templates/partials/formulas.html),
// rounded to two decimals, with −0.00 shown as 0.
export function matrixEntries(m) {
  const values = {};
  for (let row = 0; row < 4; row++) {
    for (let column = 0; column < 4; column++) {
      const value = m[4 * column + row];
      values[`r${row}c${column}`] = (Math.abs(value) < 0.005 ? 0 : value).toFixed(2);
    }
  }
  return values;
}
