import { mat4, vec4 } from "gl-matrix";

// Shift-drag of the light marker, for every lesson whose schema has lightX, lightY
// and lightZ: with Shift held, a press near the light's projected position grabs it
// and dragging moves it in the horizontal plane at its current height (the pointer's
// ray met with y = lightY, through the frame's own view and projection). Changes go
// through setParams (demo.set), so the URL and the panel follow; values are clamped
// to the parameters' ranges and rounded to their steps.
const NAMES = ["lightX", "lightY", "lightZ"];
const GRAB_RADIUS = 18; // CSS pixels around the marker's centre

export function createLightDrag(canvas, schema, getParams, getFrames, setParams) {
  const byName = new Map(schema.map((param) => [param.name, param]));
  if (!NAMES.every((name) => byName.has(name))) return null;
  let grabbed = null; // index of the frame (view) the drag started in

  // The pointer in drawing-buffer pixels, y up as GL counts it.
  const bufferPoint = (event) => {
    const box = canvas.getBoundingClientRect();
    return [
      ((event.clientX - box.left) / box.width) * canvas.width,
      ((box.bottom - event.clientY) / box.height) * canvas.height,
    ];
  };
  const viewProjection = (frame) => mat4.multiply(mat4.create(), frame.projection, frame.view);

  function frameAt([x, y]) {
    return getFrames().findIndex(({ viewport: [left, bottom, width, height] }) =>
      x >= left && x < left + width && y >= bottom && y < bottom + height);
  }

  // The frame under the pointer when it is near the light's marker there, or -1.
  function nearLight(event) {
    const point = bufferPoint(event);
    const index = frameAt(point);
    if (index < 0) return -1;
    const frame = getFrames()[index];
    const { lightX, lightY, lightZ } = getParams();
    const clip = vec4.transformMat4(vec4.create(), [lightX, lightY, lightZ, 1], viewProjection(frame));
    if (clip[3] <= 0) return -1; // behind the camera
    const [left, bottom, width, height] = frame.viewport;
    const screen = [left + ((clip[0] / clip[3] + 1) / 2) * width, bottom + ((clip[1] / clip[3] + 1) / 2) * height];
    const cssPerPixel = canvas.getBoundingClientRect().width / canvas.width;
    return Math.hypot(screen[0] - point[0], screen[1] - point[1]) * cssPerPixel <= GRAB_RADIUS ? index : -1;
  }

  // With Shift held over the marker the cursor says it can be moved.
  canvas.addEventListener("pointermove", (event) => {
    if (grabbed === null && !event.buttons) canvas.style.cursor = event.shiftKey && nearLight(event) >= 0 ? "move" : "";
  });

  return {
    // Returns true when this press grabs the light (the camera must then not orbit).
    start(event) {
      if (!event.shiftKey) return false;
      const index = nearLight(event);
      if (index < 0) return false;
      grabbed = index;
      return true;
    },
    move(event) {
      const frame = getFrames()[grabbed];
      if (!frame) return;
      const [x, y] = bufferPoint(event);
      const [left, bottom, width, height] = frame.viewport;
      const ndc = [((x - left) / width) * 2 - 1, ((y - bottom) / height) * 2 - 1];
      const inverse = mat4.invert(mat4.create(), viewProjection(frame));
      const unproject = (z) => {
        const p = vec4.transformMat4(vec4.create(), [ndc[0], ndc[1], z, 1], inverse);
        return [p[0] / p[3], p[1] / p[3], p[2] / p[3]];
      };
      const near = unproject(-1);
      const far = unproject(1);
      const lightHeight = getParams().lightY;
      const dy = far[1] - near[1];
      if (Math.abs(dy) < 1e-9) return;
      const s = (lightHeight - near[1]) / dy;
      if (s <= 0) return; // the plane y = lightY is behind the camera along this ray
      setParams({
        lightX: fit(byName.get("lightX"), near[0] + s * (far[0] - near[0])),
        lightZ: fit(byName.get("lightZ"), near[2] + s * (far[2] - near[2])),
      });
    },
    end() {
      grabbed = null;
    },
    get active() {
      return grabbed !== null;
    },
  };
}

// Clamped to the parameter's range and rounded to its step (as the panel would).
function fit(param, value) {
  const { min, max, step } = param.range;
  const clamped = Math.min(max, Math.max(min, value));
  const decimals = Math.max(0, -Math.floor(Math.log10(step ?? 0.1)));
  return Number((Math.round(clamped / (step ?? 0.1)) * (step ?? 0.1)).toFixed(decimals));
}
