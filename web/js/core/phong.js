import { mat3, mat4, vec3 } from "gl-matrix";
import { loadProgram, loadProgramOnDemand } from "./program.js";

// The course's Phong program (web/shaders/phong.*) with the per-frame and
// per-object uniforms it needs. Lessons keep their own GL state calls visible. A
// lesson whose shaders include phong-vertex.glsl and phong-light.glsl passes its
// own files and sets its extra uniforms through `uniforms`.
export async function loadPhong(gl, vertexUrl = "/static/shaders/phong.vert", fragmentUrl = "/static/shaders/phong.frag") {
  return phongProgram(gl, await loadProgram(gl, vertexUrl, fragmentUrl));
}

// The same, compiled when first used (program.js's loadProgramOnDemand): .get() gives it.
export function loadPhongOnDemand(gl, vertexUrl, fragmentUrl) {
  return loadProgramOnDemand(gl, vertexUrl, fragmentUrl, (built) => phongProgram(gl, built));
}

function phongProgram(gl, { program, uniforms: u }) {
  const modelView = mat4.create();
  const normalMatrix = mat3.create();
  let view = mat4.create();

  return {
    program,
    uniforms: u,
    // Camera and light for this frame; the light is given in world space.
    use({ view: viewMatrix, projection }, light) {
      view = viewMatrix;
      gl.useProgram(program);
      gl.uniformMatrix4fv(u.projectionMatrix, false, projection);
      gl.uniform3fv(u["light.La"], light.ambient);
      gl.uniform3fv(u["light.Ld"], light.diffuse);
      gl.uniform3fv(u["light.Ls"], light.specular);
      gl.uniform3fv(u["light.position"], vec3.transformMat4(vec3.create(), light.position, view));
    },
    setObject(model, material) {
      mat4.multiply(modelView, view, model);
      mat3.normalFromMat4(normalMatrix, modelView);
      gl.uniformMatrix4fv(u.modelViewMatrix, false, modelView);
      gl.uniformMatrix4fv(u.modelMatrix, false, model);
      gl.uniformMatrix3fv(u.normalMatrix, false, normalMatrix);
      gl.uniform3fv(u["material.Ka"], material.ambient);
      gl.uniform3fv(u["material.Kd"], material.diffuse);
      gl.uniform3fv(u["material.Ks"], material.specular);
      gl.uniform1f(u["material.shininess"], material.shininess);
      gl.uniform1f(u["material.alpha"], material.alpha);
      gl.uniform3fv(u.checkerTint, material.checkerTint ?? [1, 1, 1]);
      gl.uniform1f(u.checkerSize, material.checkerSize ?? 1);
    },
  };
}
