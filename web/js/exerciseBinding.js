// An exercise's binding of the student's shader, which runDemo takes (page.js and
// exercise.js make one): which of the lesson's uniforms reach the shader that
// demo.useShader() put in place of the lesson's file, and the exercise's own uniforms,
// set before every frame. Nothing in web/js/core/ knows about exercises: the demo calls
// these four methods, and the program loader asks linked() about an overridden shader.
//
// The uniforms, as demo.useShader({ uniforms }) gives them (exercise.toml's, through the
// server): `lesson`, the names of the lesson's uniforms that reach the shader (a struct's
// name stands for its fields; null lets all of them through, for a page that only tries a
// shader out), and `given`, name → the path in the lesson's info() of the value the
// exercise itself gives it every frame ([uniforms]). The lesson's calls for any other
// name go nowhere: a ready-made answer it keeps for its own shader never arrives.
const UNIFORM = /^\s*uniform\s+(?:(?:lowp|mediump|highp)\s+)?\w+\s+(\w+)/gm;

export function createExerciseBinding() {
  let uniforms = { lesson: null, given: {} };
  // The programs built from the student's shader, with the locations of the exercise's
  // own uniforms in each: those of the lesson state that draws (adopt() takes what an
  // init built when the state is replaced, so a disposed program is never touched).
  let live = [];
  let building = [];
  return {
    get uniforms() {
      return uniforms;
    },
    set(next) {
      uniforms = { lesson: next?.lesson ?? null, given: next?.given ?? {} };
    },
    // A program just linked from the student's shader and the lesson's other stage
    // (`lessonSource`): kept for the frames, and the names of the lesson's uniforms that
    // may reach it, those of the exercise's list and every one the lesson's own stage
    // declares, or null for all.
    linked(gl, program, lessonSource) {
      building.push({ program, given: givenUniforms(gl, program, uniforms.given) });
      if (!uniforms.lesson) return null;
      return [...uniforms.lesson, ...Array.from(lessonSource.matchAll(UNIFORM), (match) => match[1])];
    },
    // The lesson initialised (true) or not: the programs its init built are the live ones.
    adopt(initialised) {
      live = initialised ? building : [];
      building = [];
    },
    // The exercise's own uniforms, from the frame's info() (asked for only if some program
    // takes one), into every live student program. A student who declares one with
    // another type than its value's gets nothing in it.
    setGiven(gl, frameInfo) {
      let info = null;
      for (const entry of live) {
        gl.useProgram(entry.program);
        for (const { location, type, path } of Object.values(entry.given)) {
          info ??= frameInfo();
          const value = path.split(".").reduce((object, key) => object?.[key], info);
          const [size, set] = SETTERS[type] ?? [];
          if (set && (size === 1 ? typeof value === "number" || typeof value === "boolean" : value?.length === size)) {
            set(gl, location, value);
          }
        }
      }
    },
    // Every active uniform of the live student programs and the value it holds now (after a
    // frame, what the lesson and the exercise set in it): what the exercise's tests check,
    // that nothing handed to the student's shader gives the answer away.
    values(gl) {
      const values = {};
      for (const { program } of live) {
        const count = gl.getProgramParameter(program, gl.ACTIVE_UNIFORMS);
        for (let i = 0; i < count; i++) {
          const { name } = gl.getActiveUniform(program, i);
          const value = gl.getUniform(program, gl.getUniformLocation(program, name));
          values[name] = ArrayBuffer.isView(value) || Array.isArray(value) ? Array.from(value) : value;
        }
      }
      return values;
    },
  };
}

function givenUniforms(gl, program, given) {
  const found = {};
  const count = gl.getProgramParameter(program, gl.ACTIVE_UNIFORMS);
  for (let i = 0; i < count; i++) {
    const { name, type } = gl.getActiveUniform(program, i);
    const path = given[name];
    if (path) found[name] = { location: gl.getUniformLocation(program, name), type, path };
  }
  return found;
}

// type → how many numbers it takes, and how they are set.
const SETTERS = {
  [WebGL2RenderingContext.FLOAT]: [1, (gl, location, value) => gl.uniform1f(location, value)],
  [WebGL2RenderingContext.FLOAT_VEC2]: [2, (gl, location, value) => gl.uniform2fv(location, value)],
  [WebGL2RenderingContext.FLOAT_VEC3]: [3, (gl, location, value) => gl.uniform3fv(location, value)],
  [WebGL2RenderingContext.FLOAT_VEC4]: [4, (gl, location, value) => gl.uniform4fv(location, value)],
  [WebGL2RenderingContext.FLOAT_MAT3]: [9, (gl, location, value) => gl.uniformMatrix3fv(location, false, value)],
  [WebGL2RenderingContext.FLOAT_MAT4]: [16, (gl, location, value) => gl.uniformMatrix4fv(location, false, value)],
  [WebGL2RenderingContext.INT]: [1, (gl, location, value) => gl.uniform1i(location, value)],
  [WebGL2RenderingContext.BOOL]: [1, (gl, location, value) => gl.uniform1i(location, value ? 1 : 0)],
};
