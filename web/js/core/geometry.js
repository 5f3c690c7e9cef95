// The course's example models and drawSolid(). Attributes use fixed locations
// (layout(location = 0/1) in the shaders), so any mesh works with any program.
export const POSITION_LOCATION = 0;
export const NORMAL_LOCATION = 1;

// One square face: corners centre ± u/2 ± v/2, counter-clockwise seen from
// outside because u × v points along the outward normal.
function face(center, u, v, normal) {
  const corner = (su, sv) => center.map((c, i) => c + 0.5 * su * u[i] + 0.5 * sv * v[i]);
  return {
    vertices: [corner(-1, -1), corner(1, -1), corner(1, 1), corner(-1, 1)].flat(),
    normals: Array(4).fill(normal).flat(),
  };
}

function model(name, faces) {
  const indices = faces.flatMap((_, f) => [0, 1, 2, 0, 2, 3].map((i) => 4 * f + i));
  return {
    name,
    vertices: new Float32Array(faces.flatMap((f) => f.vertices)),
    normals: new Float32Array(faces.flatMap((f) => f.normals)),
    indices: new Uint16Array(indices),
  };
}

// Unit cube centred at the origin. Face order (+X, −X, +Y, −Y, +Z, −Z) is also the
// order in which its faces blend when nothing is culled: tests rely on it.
export const exampleCube = model("cube", [
  face([0.5, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0, 0]),
  face([-0.5, 0, 0], [0, 0, 1], [0, 1, 0], [-1, 0, 0]),
  face([0, 0.5, 0], [0, 0, 1], [1, 0, 0], [0, 1, 0]),
  face([0, -0.5, 0], [1, 0, 0], [0, 0, 1], [0, -1, 0]),
  face([0, 0, 0.5], [1, 0, 0], [0, 1, 0], [0, 0, 1]),
  face([0, 0, -0.5], [0, 1, 0], [1, 0, 0], [0, 0, -1]),
]);

// Unit square on the XZ plane (y = 0), facing +Y.
export const examplePlane = model("plane", [face([0, 0, 0], [0, 0, 1], [1, 0, 0], [0, 1, 0])]);

// Sphere of radius 0.5 centred at the origin (the unit cube's inscribed sphere), as
// `stacks` rings of `slices` quads, counter-clockwise seen from outside. The normal
// of each vertex is its position scaled to unit length: per-fragment lighting then
// looks round even though the triangles are flat.
export function sphere(slices = 64, stacks = 32) {
  const vertices = [];
  const normals = [];
  for (let stack = 0; stack <= stacks; stack++) {
    const polar = (stack / stacks) * Math.PI; // 0 at +Y, π at −Y
    for (let slice = 0; slice <= slices; slice++) {
      const azimuth = (slice / slices) * 2 * Math.PI;
      const normal = [Math.sin(polar) * Math.sin(azimuth), Math.cos(polar), Math.sin(polar) * Math.cos(azimuth)];
      normals.push(...normal);
      vertices.push(...normal.map((n) => 0.5 * n));
    }
  }
  const indices = [];
  const ring = slices + 1;
  for (let stack = 0; stack < stacks; stack++) {
    for (let slice = 0; slice < slices; slice++) {
      const top = stack * ring + slice;
      const bottom = top + ring;
      indices.push(top, bottom, bottom + 1, top, bottom + 1, top + 1);
    }
  }
  return {
    name: "sphere",
    vertices: new Float32Array(vertices),
    normals: new Float32Array(normals),
    indices: new Uint16Array(indices),
  };
}

export const exampleSphere = sphere();

// The mesh keeps its buffers as well as its VAO: deleteMesh() frees them all.
export function createMesh(gl, geometry) {
  const vao = gl.createVertexArray();
  gl.bindVertexArray(vao);
  const attribute = (location, data) => {
    const buffer = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
    gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
    gl.enableVertexAttribArray(location);
    gl.vertexAttribPointer(location, 3, gl.FLOAT, false, 0, 0);
    return buffer;
  };
  const positions = attribute(POSITION_LOCATION, geometry.vertices);
  const normals = attribute(NORMAL_LOCATION, geometry.normals);
  const indices = gl.createBuffer();
  gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, indices);
  gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, geometry.indices, gl.STATIC_DRAW);
  gl.bindVertexArray(null);
  return { gl, vao, buffers: [positions, normals, indices], count: geometry.indices.length, shape: geometry.name };
}

export function deleteMesh(gl, mesh) {
  gl.deleteVertexArray(mesh.vao);
  mesh.buffers.forEach((buffer) => gl.deleteBuffer(buffer));
}

export function drawSolid(mesh) {
  const { gl } = mesh;
  gl.bindVertexArray(mesh.vao);
  gl.drawElements(gl.TRIANGLES, mesh.count, gl.UNSIGNED_SHORT, 0);
  gl.bindVertexArray(null);
}
