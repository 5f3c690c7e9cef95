import { DemoError } from "./errors.js";

// Compile and link with the file name kept, so an error says where it is. `parts`
// are the files the source was put together from (see loadShaderSource): source
// string i of the compiler's log is parts[i].
export function compileShader(gl, type, source, file, parts = [{ file, source }]) {
  const shader = gl.createShader(type);
  gl.shaderSource(shader, source);
  gl.compileShader(shader);
  const log = gl.getShaderInfoLog(shader) || "";
  if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) {
    gl.deleteShader(shader);
    const { string, line } = firstError(log);
    const part = parts[string] ?? parts[0];
    throw new DemoError("error.shader", { file: part.file, line }, `${log.trim()}\n\n${excerpt(part.source, line)}`);
  }
  if (log.trim()) console.error(`[shader] ${file}: ${log.trim()}`);
  return shader;
}

// ANGLE and most drivers write "ERROR: STRING:LINE: message".
export function firstErrorLine(log) {
  return firstError(log).line;
}

function firstError(log) {
  const match = /(?:ERROR|WARNING):\s*(\d+):(\d+):/.exec(log);
  return match ? { string: Number(match[1]), line: Number(match[2]) } : { string: 0, line: "?" };
}

// The offending line with one line of context each side, numbered like the log.
function excerpt(source, line) {
  if (typeof line !== "number") return "";
  const lines = source.split("\n");
  const numbered = [];
  for (let n = Math.max(1, line - 1); n <= Math.min(lines.length, line + 1); n++) {
    numbered.push(`${n === line ? "→" : " "} ${String(n).padStart(3)} │ ${lines[n - 1]}`);
  }
  return numbered.join("\n");
}

// The shaders are deleted once linked (GL frees them with the program), so a
// lesson's dispose() frees a program with gl.deleteProgram alone. One that fails
// to compile or link leaves nothing behind: an exercise's page compiles again
// after every edit, a grader's page for every submission.
export function createProgram(gl, vertex, fragment) {
  const vertexShader = compileShader(gl, gl.VERTEX_SHADER, vertex.source, vertex.file, vertex.parts);
  let fragmentShader;
  try {
    fragmentShader = compileShader(gl, gl.FRAGMENT_SHADER, fragment.source, fragment.file, fragment.parts);
  } catch (error) {
    gl.deleteShader(vertexShader);
    throw error;
  }
  const program = gl.createProgram();
  gl.attachShader(program, vertexShader);
  gl.attachShader(program, fragmentShader);
  gl.linkProgram(program);
  gl.deleteShader(vertexShader);
  gl.deleteShader(fragmentShader);
  const log = gl.getProgramInfoLog(program) || "";
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) {
    gl.deleteProgram(program);
    throw new DemoError("error.link", { file: `${vertex.file} + ${fragment.file}` }, log.trim());
  }
  if (log.trim()) console.error(`[shader] ${vertex.file} + ${fragment.file}: ${log.trim()}`);
  if (!vertex.overridden && !fragment.overridden) return { program, uniforms: uniformLocations(gl, program) };
  // A program of an overridden shader (demo.useShader): only the uniforms its binding lets through.
  const allowed = overriddenLink(gl, program, vertex.overridden ? fragment.source : vertex.source);
  return { program, uniforms: uniformLocations(gl, program, allowed) };
}

// name → location of the program's active uniforms; with `allowed` (an exercise's
// list), only those whose name, or struct's name, is in it.
function uniformLocations(gl, program, allowed = null) {
  const locations = {};
  const count = gl.getProgramParameter(program, gl.ACTIVE_UNIFORMS);
  for (let i = 0; i < count; i++) {
    const { name } = gl.getActiveUniform(program, i);
    const bare = name.replace(/\[0\]$/, "");
    if (allowed && !allowed.includes(bare) && !allowed.includes(bare.split(".")[0])) continue;
    locations[bare] = gl.getUniformLocation(program, name);
  }
  return locations;
}

export async function fetchText(url) {
  let response;
  try {
    response = await fetch(url);
  } catch (error) {
    throw new DemoError("error.load", { file: url, status: error.message });
  }
  if (!response.ok) throw new DemoError("error.load", { file: url, status: response.status });
  return response.text();
}

// Promise.all for a lesson's programs, all or none: when one fails (a student's shader
// that does not compile), the others that linked are deleted before the error goes on,
// since a grader's page reloads hundreds of shaders and would keep every one of them.
export async function allPrograms(gl, pending) {
  const settled = await Promise.allSettled(pending);
  const failure = settled.find((result) => result.status === "rejected");
  if (!failure) return settled.map((result) => result.value);
  for (const { status, value } of settled) {
    if (status === "fulfilled" && value?.program) gl.deleteProgram(value.program);
  }
  throw failure.reason;
}

export async function loadProgram(gl, vertexUrl, fragmentUrl) {
  const [vertex, fragment] = await Promise.all([loadShaderSource(vertexUrl), loadShaderSource(fragmentUrl)]);
  return createProgram(gl, vertex, fragment);
}

// A program whose sources load with the lesson but that compiles the first time it is
// used: a mode that the defaults never draw costs nothing to a page that reloads the
// lesson often (an exercise's page after every edit, a grader's for every submission).
// `build` makes what the lesson uses of { program, uniforms } (loadPhong's wrapper).
export async function loadProgramOnDemand(gl, vertexUrl, fragmentUrl, build = (built) => built) {
  const [vertex, fragment] = await Promise.all([loadShaderSource(vertexUrl), loadShaderSource(fragmentUrl)]);
  let built = null;
  return {
    get: () => (built ??= build(createProgram(gl, vertex, fragment))),
    delete: () => built && gl.deleteProgram(built.program),
  };
}

// A line `// #include "name.glsl"` pulls in that file (next to the shader) when the
// program loads, so two shaders share one function instead of two copies; an
// included file may include others. #line directives keep the compiler's numbers
// those of each file: source string 0 is the shader itself and 1, 2, … its includes
// in the order they are met, so an error still names its own file and line.
const INCLUDE = /^[ \t]*\/\/ #include "([\w.-]+)"[ \t]*$/;

// demo.useShader() puts other code (an exercise's student's) in place of one of the
// lesson's shader files: url → source, used instead of fetching the file (an included one too).
export const shaderOverrides = new Map();

// What a program linked from an overridden shader is told to (the binding runDemo was
// given): the program and the lesson's other stage's source in, the names of the
// uniforms the lesson may set in it out, or null for all.
let overriddenLink = () => null;
export function onOverriddenLink(link) {
  overriddenLink = link;
}

// The files themselves are fetched once per page: a lesson's reload (after every edit
// on an exercise's page, for every submission on a grader's) reads them from here.
const fetchedShaders = new Map();

const shaderText = async (url) => {
  if (shaderOverrides.has(url)) return shaderOverrides.get(url);
  if (!fetchedShaders.has(url)) fetchedShaders.set(url, fetchText(url).catch((error) => {
    fetchedShaders.delete(url); // a failed fetch is tried again next time
    throw error;
  }));
  return fetchedShaders.get(url);
};

export async function loadShaderSource(url) {
  const parts = [];
  const expanded = [];
  await expandIncludes(url, await shaderText(url), parts, expanded);
  // The newline ends a directive on the last line (a shader may end with an include).
  return { source: `${expanded.join("\n")}\n`, file: parts[0].file, parts, overridden: shaderOverrides.has(url) };
}

async function expandIncludes(url, source, parts, expanded) {
  const string = parts.length;
  parts.push({ file: shaderName(url), source });
  const folder = url.slice(0, url.lastIndexOf("/") + 1);
  for (const [index, line] of source.replace(/\n$/, "").split("\n").entries()) {
    const match = INCLUDE.exec(line);
    if (!match) {
      expanded.push(line);
      continue;
    }
    expanded.push(`#line 1 ${parts.length}`);
    await expandIncludes(folder + match[1], await shaderText(folder + match[1]), parts, expanded);
    expanded.push(`#line ${index + 2} ${string}`);
  }
}

const shaderName = (url) => url.replace(/^\/static\//, "");
