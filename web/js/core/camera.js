import { mat4 } from "gl-matrix";

export const FIELD_OF_VIEW = Math.PI / 4;
export const NEAR = 0.1;
export const FAR = 100;

// Orbit camera from the yaw, pitch and distance parameters (degrees and world units).
export function orbitCamera({ yaw, pitch, distance }, aspect, target = [0, 0.6, 0]) {
  const y = (yaw * Math.PI) / 180;
  const p = (pitch * Math.PI) / 180;
  const eye = [
    target[0] + distance * Math.cos(p) * Math.sin(y),
    target[1] + distance * Math.sin(p),
    target[2] + distance * Math.cos(p) * Math.cos(y),
  ];
  return {
    eye,
    view: mat4.lookAt(mat4.create(), eye, target, [0, 1, 0]),
    projection: mat4.perspective(mat4.create(), FIELD_OF_VIEW, aspect, NEAR, FAR),
  };
}

// Mouse drag, wheel, touch (one finger orbits, two pinch) and keyboard, all
// reported as new camera parameters so the URL always holds the view. A press
// that does not move is a click: onClick(x, y) in drawing-buffer pixels. `grab`
// (optional, e.g. lightDrag.js) may claim a press first: then it gets the drag
// and the camera stays put.
export function attachOrbitControls(canvas, getParams, setParams, onClick = () => {}, grab = null) {
  const pointers = new Map();
  let pinch = null;
  let travel = 0;

  const orbit = (dx, dy) => {
    const { yaw, pitch } = getParams();
    setParams({ yaw: tenths(wrapDegrees(yaw - dx * 0.4)), pitch: tenths(clamp(pitch + dy * 0.4, -89, 89)) });
  };
  const zoom = (factor) => setParams({ distance: tenths(clamp(getParams().distance * factor, 3, 30)) });

  canvas.addEventListener("pointerdown", (event) => {
    canvas.setPointerCapture(event.pointerId);
    if (pointers.size === 0 && grab?.start(event)) return;
    pointers.set(event.pointerId, { x: event.clientX, y: event.clientY });
    pinch = null;
    travel = 0;
  });
  canvas.addEventListener("pointermove", (event) => {
    if (grab?.active) return grab.move(event);
    const last = pointers.get(event.pointerId);
    if (!last) return;
    const current = { x: event.clientX, y: event.clientY };
    pointers.set(event.pointerId, current);
    travel += Math.abs(current.x - last.x) + Math.abs(current.y - last.y);
    if (pointers.size === 1) {
      orbit(current.x - last.x, current.y - last.y);
    } else if (pointers.size === 2) {
      const [a, b] = [...pointers.values()];
      const span = Math.hypot(a.x - b.x, a.y - b.y);
      if (pinch) zoom(pinch / span);
      pinch = span;
    }
  });
  const release = (event) => {
    pointers.delete(event.pointerId);
    pinch = null;
  };
  canvas.addEventListener("pointerup", (event) => {
    if (grab?.active) return grab.end();
    if (pointers.size === 1 && travel < 3) {
      const box = canvas.getBoundingClientRect();
      const x = Math.floor(((event.clientX - box.left) / box.width) * canvas.width);
      const y = Math.floor(((event.clientY - box.top) / box.height) * canvas.height);
      onClick(x, y);
    }
    release(event);
  });
  canvas.addEventListener("pointercancel", (event) => {
    grab?.end();
    release(event);
  });
  canvas.addEventListener(
    "wheel",
    (event) => {
      event.preventDefault();
      zoom(Math.exp(event.deltaY * 0.001));
    },
    { passive: false },
  );
  canvas.addEventListener("keydown", (event) => {
    const keys = {
      ArrowLeft: () => orbit(-12, 0),
      ArrowRight: () => orbit(12, 0),
      ArrowUp: () => orbit(0, -12),
      ArrowDown: () => orbit(0, 12),
      "+": () => zoom(0.9),
      "=": () => zoom(0.9),
      "-": () => zoom(1 / 0.9),
    };
    if (keys[event.key]) {
      event.preventDefault();
      keys[event.key]();
    }
  });
}

// Tenths keep shared URLs short without a visible jump.
const tenths = (value) => Math.round(value * 10) / 10;
const clamp = (value, low, high) => Math.min(high, Math.max(low, value));
const wrapDegrees = (angle) => ((((angle + 180) % 360) + 360) % 360) - 180;
