import { DemoError } from "./errors.js";

// Compile and link with the file name kept, so an error says where it is.
export function compileShader(gl, type, source, file) {
  const shader = gl.createShader(type);
  gl.shaderSource(shader, source);
  gl.compileShader(shader);
  const log = gl.getShaderInfoLog(shader) || "";
  if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) {
    gl.deleteShader(shader);
    const line = firstErrorLine(log);
    throw new DemoError("error.shader", { file, line }, `${log.trim()}\n\n${excerpt(source, line)}`);
  }
  if (log.trim()) console.error(`[shader] ${file}: ${log.trim()}`);
  return shader;
}

// ANGLE and most drivers write "ERROR: 0:LINE: message".
export function firstErrorLine(log) {
  const match = /(?:ERROR|WARNING):\s*\d+:(\d+):/.exec(log);
  return match ? Number(match[1]) : "?";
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

export function createProgram(gl, vertex, fragment) {
  const program = gl.createProgram();
  gl.attachShader(program, compileShader(gl, gl.VERTEX_SHADER, vertex.source, vertex.file));
  gl.attachShader(program, compileShader(gl, gl.FRAGMENT_SHADER, fragment.source, fragment.file));
  gl.linkProgram(program);
  const log = gl.getProgramInfoLog(program) || "";
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) {
    throw new DemoError("error.link", { file: `${vertex.file} + ${fragment.file}` }, log.trim());
  }
  if (log.trim()) console.error(`[shader] ${vertex.file} + ${fragment.file}: ${log.trim()}`);
  return { program, uniforms: uniformLocations(gl, program) };
}

function uniformLocations(gl, program) {
  const locations = {};
  const count = gl.getProgramParameter(program, gl.ACTIVE_UNIFORMS);
  for (let i = 0; i < count; i++) {
    const { name } = gl.getActiveUniform(program, i);
    locations[name.replace(/\[0\]$/, "")] = gl.getUniformLocation(program, name);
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

export async function loadProgram(gl, vertexUrl, fragmentUrl) {
  const [vertexSource, fragmentSource] = await Promise.all([fetchText(vertexUrl), fetchText(fragmentUrl)]);
  return createProgram(
    gl,
    { source: vertexSource, file: shaderName(vertexUrl) },
    { source: fragmentSource, file: shaderName(fragmentUrl) },
  );
}

const shaderName = (url) => url.replace(/^\/static\//, "");
