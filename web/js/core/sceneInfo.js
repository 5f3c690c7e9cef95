// What info() tells the tests about one scene object ({name, mesh, model,
// material}): enough for the tests/oracle/ package to intersect and shade it in numpy.
export function objectInfo(object, material = object.material) {
  return {
    name: object.name,
    shape: object.mesh.shape,
    model: Array.from(object.model),
    material,
    transparent: Boolean(object.transparent),
  };
}
