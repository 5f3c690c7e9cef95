import { DemoError } from "./errors.js";

// alpha: false — the page compositor then ignores the framebuffer's alpha, so the
// colour on screen is exactly the RGB the over operator produced.
// antialias: false — edges stay exact, so tests can compute pixels analytically.
// stencil: true — shadows and mirrors need it.
export const CONTEXT_ATTRIBUTES = Object.freeze({
  alpha: false,
  antialias: false,
  depth: true,
  stencil: true,
  preserveDrawingBuffer: false,
});

export function createContext(canvas) {
  const gl = canvas.getContext("webgl2", CONTEXT_ATTRIBUTES);
  if (!gl) throw new DemoError("error.webgl2");
  return gl;
}
