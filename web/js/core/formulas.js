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

// A plane N·x + d = 0 as the values %nx%, %ny%, %nz%, %d% of a live formula: whole
// numbers as such (the default planes), two decimals once a tilt makes them otherwise.
export function planeEntries([nx, ny, nz, d]) {
  const shown = (x) => (Object.is(x, -0) || Math.abs(x) < 0.005 ? 0 : x).toFixed(Number.isInteger(x) ? 0 : 2);
  return { nx: shown(nx), ny: shown(ny), nz: shown(nz), d: shown(d) };
}
