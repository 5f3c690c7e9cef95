import { orbitCamera, attachOrbitControls } from "./camera.js";
import { createContext } from "./context.js";
import { DemoError, showError } from "./errors.js";
import { createTranslator } from "./i18n.js";
import { loadBufferViews, STENCIL_PALETTE } from "./bufferView.js";
import { resetSettings } from "./glState.js";
import { createLightDrag } from "./lightDrag.js";
import { buildPanel } from "./panel.js";
import { coerce, defaults, parseQuery, toQuery } from "./params.js";
import { onOverriddenLink, shaderOverrides } from "./program.js";
import { readImage } from "./snapshot.js";
import { createPassTimer, NO_TIMER } from "./timing.js";

const ASPECT = 2 / 3; // height / width of a canvas that fits the page
const ANIMATION_DEGREES_PER_SECOND = 20;

// The demo contract shared by every lesson (window.demo): ready, params, set(),
// load(), info(), snapshot(), gl, canvas. A lesson module exports init(gl, { redraw }),
// dispose(gl, state) (frees what init made), draw(gl, state, frame), drawPlain(gl,
// state, frame), info(state, frame) and optionally views(params) and panelLinks.
// draw() finds the GL state at the baseline of glState.js with the frame's output
// bound, and leaves it so; it wraps each pass of its listing in frame.timer.begin(id)
// … frame.timer.end() (timing.js). onFrame(params, info) lets the page follow each frame.
//
// `editable` (an exercise's page, where the student rewrites one shader): a lesson
// that fails to initialise leaves the demo alive, showing the error on a blank
// canvas, and demo.reload() initialises it again with the new code.
// `binding` (web/js/exerciseBinding.js): what reaches a shader demo.useShader() puts in
// place of the lesson's file; `shader` ({ url, source, uniforms }): one used from the start.
export async function runDemo(lesson, pageData, elements, onFrame = () => {},
  { editable = false, binding = null, shader = null } = {}) {
  const { canvas, panel, warnings: warningBox, overlay, error: errorBox, inspector, legend } = elements;
  const t = createTranslator(pageData.messages);
  const schema = pageData.demo.params;
  const byName = new Map(schema.map((param) => [param.name, param]));
  const parsed = parseQuery(location.search, schema, t);
  let params = parsed.values;
  showWarnings(warningBox, parsed.warnings);

  onOverriddenLink((gl, program, lessonSource) => binding?.linked(gl, program, lessonSource) ?? null);
  if (shader) useOverride(shader);
  let gl, bufferViews;
  let state = null; // null while the lesson could not initialise (editable pages only)
  let lessonError = null;
  // redraw(): a lesson whose data arrive later (a server's reference) asks for a frame.
  const redraw = () => requestFrame().catch(() => {}); // a failed frame already shows its error
  try {
    gl = createContext(canvas);
    gl.enable(gl.DEPTH_TEST); // the baseline's one change to WebGL's initial state (glState.js)
    const [initialised, views] = await Promise.allSettled([lesson.init(gl, { redraw }), loadBufferViews(gl)]);
    if (views.status === "rejected") throw views.reason;
    bufferViews = views.value;
    binding?.adopt(initialised.status === "fulfilled");
    if (initialised.status === "rejected" && !editable) throw initialised.reason;
    if (initialised.status === "rejected") {
      lessonError = initialised.reason;
      showError(errorBox, lessonError, t);
    } else {
      state = initialised.value;
    }
  } catch (error) {
    showError(errorBox, error, t);
    console.error(error);
    throw error;
  }

  function bindingOf(uniforms) {
    return { lesson: uniforms?.lesson ?? null, given: uniforms?.given ?? {} };
  }
  function useOverride({ url, source, uniforms = null }) {
    shaderOverrides.clear();
    shaderOverrides.set(url, source);
    binding?.set(uniforms);
  }

  const startTime = performance.now();
  const cameraParams = (time) =>
    params.animate ? { ...params, yaw: params.yaw + ((time - startTime) / 1000) * ANIMATION_DEGREES_PER_SECOND } : params;

  // One frame: every view of the lesson in its own viewport, left to right, drawn
  // to the canvas or, for a buffer view, to an FBO shown afterwards. frame.target
  // is where the lesson's final image goes; frame.bindOutput() binds it, in the
  // view's viewport and scissored to it (so that a clear stays in the view), before
  // draw() and after each of its passes into an FBO of its own (withTarget).
  function render(time = performance.now()) {
    const views = lesson.views ? lesson.views(params) : [{ params: {} }];
    fitCanvas(canvas, params, views.length);
    if (!state) return renderNothing();
    const timer = frameTimer();
    timer.startFrame();
    let target = null;
    if (params.buffer !== "color") {
      bufferViews.target.resize(canvas.width, canvas.height);
      target = bufferViews.target.framebuffer;
    }
    const frames = views.map((view, index) => {
      const width = Math.floor(canvas.width / views.length);
      const viewport = [index * width, 0, index === views.length - 1 ? canvas.width - index * width : width, canvas.height];
      const camera = orbitCamera(cameraParams(time), viewport[2] / viewport[3]);
      const bindOutput = () => {
        gl.bindFramebuffer(gl.FRAMEBUFFER, target);
        gl.viewport(...viewport);
        gl.enable(gl.SCISSOR_TEST);
        gl.scissor(...viewport);
      };
      return { ...camera, viewport, target, bindOutput, timer, params: { ...params, ...view.params }, label: view.label };
    });
    for (const frame of frames) {
      frame.bindOutput();
      binding?.setGiven(gl, () => lesson.info(state, frame));
      lesson.draw(gl, state, frame);
      resetSettings(gl); // the lesson's blendFunc, stencilOp, … and program (glState.js)
    }
    // Back to the baseline: the canvas, whole. The buffer views keep it.
    gl.disable(gl.SCISSOR_TEST);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.viewport(0, 0, canvas.width, canvas.height);
    // Half to one and a half camera distances: the scene's depths, at good contrast.
    if (params.buffer === "depth") bufferViews.showDepth(0.5 * params.distance, 1.5 * params.distance);
    stencilCounts = params.buffer === "stencil" ? bufferViews.showStencil() : null;
    timer.finishFrame();
    const glError = gl.getError();
    if (glError !== gl.NO_ERROR && !gl.isContextLost()) console.error(`WebGL error 0x${glError.toString(16)} in ${pageData.slug}`);
    lastFrames = frames;
    return frames;
  }
  let lastFrames = [];
  let stencilCounts = null;

  // timing=on: frame.timer times each pass (timing.js); off, it is the shared no-op
  // and the queries of the last timer are deleted.
  let passTimer = null;
  function frameTimer() {
    if (params.timing !== "on") {
      passTimer?.dispose();
      passTimer = null;
      return NO_TIMER;
    }
    passTimer ??= createPassTimer(gl, t);
    return passTimer;
  }

  // No lesson to draw (its shader did not compile): a cleared canvas under the error.
  function renderNothing() {
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.viewport(0, 0, canvas.width, canvas.height);
    gl.clearColor(0, 0, 0, 0);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT | gl.STENCIL_BUFFER_BIT);
    lastFrames = [];
    stencilCounts = null;
    return lastFrames;
  }

  // Frames are drawn in requestAnimationFrame; every promise waiting for the next
  // frame settles after it (and rejects if drawing it failed).
  let scheduled = false;
  let waiting = [];
  function requestFrame() {
    return new Promise((resolve, reject) => {
      waiting.push({ resolve, reject });
      if (!scheduled) {
        scheduled = true;
        requestAnimationFrame(onAnimationFrame);
      }
    });
  }
  function onAnimationFrame(time) {
    scheduled = false;
    const settle = waiting;
    waiting = [];
    try {
      render(time);
      refreshPage();
    } catch (error) {
      showError(errorBox, error, t);
      console.error(error);
      settle.forEach(({ reject }) => reject(error));
      return;
    }
    settle.forEach(({ resolve }) => resolve());
    // Animation, and timing: a query's result arrives some frames later.
    if (params.animate || params.timing === "on") requestFrame();
  }

  // The reference for the benchmark: the same scene drawn once, opaque, no effect.
  function renderPlain() {
    fitCanvas(canvas, params);
    const viewport = [0, 0, canvas.width, canvas.height];
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.viewport(...viewport);
    const camera = orbitCamera(params, canvas.width / canvas.height);
    lesson.drawPlain(gl, state, { ...camera, viewport, target: null, timer: NO_TIMER, params });
    resetSettings(gl);
  }

  const updatePanel = buildPanel(panel, schema, pageData.lang, t, (partial) => {
    const links = lesson.panelLinks ?? {};
    const linked = Object.keys(partial).reduce((all, name) => ({ ...all, ...(links[name]?.(partial[name]) ?? {}) }), {});
    demo.set({ ...partial, ...linked });
  }, () => demo.reset());

  // The URL and the panel follow every accepted change at once.
  function publishParams() {
    const query = toQuery(params, schema, new URLSearchParams(location.search));
    history.replaceState(null, "", query ? `${location.pathname}?${query}` : location.pathname);
    const views = lesson.views ? lesson.views(params) : [];
    updatePanel(params, location.href, new Set(views.flatMap((view) => Object.keys(view.params))));
  }

  function refreshPage() {
    showLabels(overlay, lastFrames, canvas, t);
    showStencilLegend(legend, stencilCounts, t);
    onFrame(params, demo.info());
  }

  const demo = {
    gl,
    canvas,
    get params() {
      return { ...params };
    },
    ready: null,
    // Validates the whole partial first: an invalid value rejects and changes nothing.
    set(partial) {
      const next = { ...params };
      for (const [name, raw] of Object.entries(partial)) {
        const param = byName.get(name);
        if (!param) return Promise.reject(new Error(t("warn.unknown", { name })));
        try {
          next[name] = coerce(param, raw === null ? "" : String(raw));
        } catch (reason) {
          const message = t("warn.invalid", { name, value: raw, reason: t(reason.key, reason.values), default: param.default });
          return Promise.reject(new Error(message));
        }
      }
      params = next;
      publishParams();
      return requestFrame();
    },
    // The schema's defaults, then `values`: the page as loading the URL of `values`
    // draws it, in one frame (graders and tests reuse a page this way). Validated like set().
    load(values) {
      return demo.set({ ...defaults(schema), ...values });
    },
    reset(groups = ["technique", "mistakes"]) {
      const initial = defaults(schema.filter((param) => groups.includes(param.group)));
      return demo.set(initial);
    },
    // The error that keeps the lesson from drawing (editable pages), or null.
    get error() {
      return lessonError;
    },
    // An editable page's new code: the lesson initialised again; rejects with the
    // error (and shows it) if it does not initialise. The old state keeps drawing
    // until then, and lesson.dispose() frees its GL objects once it is replaced
    // (by the new state or by null): a grader's page reloads hundreds of times.
    async reload() {
      const replace = (next) => {
        if (state) lesson.dispose?.(gl, state);
        state = next;
      };
      try {
        replace(await lesson.init(gl, { redraw }));
        binding?.adopt(true);
        lessonError = null;
        errorBox.hidden = true;
      } catch (error) {
        replace(null);
        binding?.adopt(false);
        lessonError = error;
        showError(errorBox, error, t);
        await requestFrame();
        throw error;
      }
      return requestFrame();
    },
    // The lesson drawn with `source` in place of its shader file `url` (an exercise's
    // student's code) and `uniforms` the binding of it (see runDemo): the lesson is
    // initialised again, as reload() does, and drawn. When it already draws exactly that,
    // nothing changes and no frame is drawn: a grader sets the next configuration at once.
    useShader({ url, source, uniforms = null }) {
      const drawing = shaderOverrides.size === 1 && shaderOverrides.get(url) === source
        && JSON.stringify(binding?.uniforms) === JSON.stringify(bindingOf(uniforms));
      if (drawing && !lessonError && errorBox.hidden) return Promise.resolve();
      useOverride({ url, source, uniforms });
      return demo.reload();
    },
    // The lesson's own shader files again.
    resetShaders() {
      shaderOverrides.clear();
      binding?.set(null);
      return demo.reload();
    },
    // Every uniform of the programs built from useShader()'s source, and the value it holds now.
    shaderUniforms() {
      return binding?.values(gl) ?? {};
    },
    // What draws: the GPU's name (unmasked when the browser tells it), e.g. SwiftShader's.
    get renderer() {
      const debug = gl.getExtension("WEBGL_debug_renderer_info");
      return gl.getParameter(debug ? debug.UNMASKED_RENDERER_WEBGL : gl.RENDERER);
    },
    // The text of the error the page shows (a shader's log, a failed frame), or null.
    get shownError() {
      return errorBox.hidden ? null : errorBox.innerText;
    },
    info() {
      const frames = lastFrames.length ? lastFrames : render();
      const [first] = frames;
      if (!first) return { canvas: [canvas.width, canvas.height], error: String(lessonError?.message ?? lessonError) };
      return {
        canvas: [canvas.width, canvas.height],
        camera: { view: Array.from(first.view), projection: Array.from(first.projection), eye: first.eye },
        views: frames.map((frame) => ({
          viewport: frame.viewport,
          view: Array.from(frame.view),
          projection: Array.from(frame.projection),
          params: frame.params,
        })),
        ...(stencilCounts && { stencilView: { palette: STENCIL_PALETTE, counts: [...stencilCounts] } }),
        ...(passTimer && { timing: passTimer.report() }),
        ...lesson.info(state, first),
      };
    },
    snapshot() {
      render();
      return readImage(gl);
    },
    // One pixel of the final image, (0, 0) at the top left: what the student clicked.
    pixel(x, y) {
      render();
      const rgba = new Uint8Array(4);
      gl.readPixels(x, canvas.height - 1 - y, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, rgba);
      return Array.from(rgba);
    },
    // Benchmark hook: the times of `frames` synchronous frames (plus two unrecorded
    // warm-up frames). A 1×1 readPixels after each waits for the GPU's work.
    timeFrames(frames, { plain = false } = {}) {
      const pixel = new Uint8Array(4);
      const times = [];
      for (let i = 0; i < frames + 2; i++) {
        const start = performance.now();
        if (plain) renderPlain();
        else render();
        gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
        if (i >= 2) times.push(performance.now() - start);
      }
      return times;
    },
  };
  // A lost context (GPU reset, too many tabs) loses every buffer and program:
  // say so, and start again from the same URL when the browser gives it back.
  canvas.addEventListener("webglcontextlost", (event) => {
    event.preventDefault();
    showError(errorBox, new DemoError("error.context-lost"), t);
  });
  canvas.addEventListener("webglcontextrestored", () => location.reload());
  // Lessons with a light position (lightX/lightY/lightZ) also let Shift-drag move it.
  const lightDrag = createLightDrag(canvas, schema, () => params, () => lastFrames, (partial) => demo.set(partial));
  attachOrbitControls(canvas, () => params, (partial) => demo.set(partial), (x, y) => {
    showPixel(inspector, demo.pixel(x, y), x, y, t);
  }, lightDrag);
  publishParams();
  new ResizeObserver(() => requestFrame()).observe(canvas.parentElement);
  window.demo = demo;
  demo.ready = requestFrame().then(() => demo);
  return demo;
}

// width/height fix the drawing buffer in pixels (tests use small ones); otherwise
// the canvas fills its frame at the device pixel ratio. Side-by-side views get
// square panels.
function fitCanvas(canvas, params, panels = 1) {
  const aspect = panels > 1 ? 1 / panels : ASPECT;
  let width, height;
  if (params.width || params.height) {
    width = params.width ?? Math.round(params.height / aspect);
    height = params.height ?? Math.round(params.width * aspect);
    canvas.style.width = `${width}px`;
    canvas.style.height = `${height}px`;
  } else {
    canvas.style.width = "100%";
    const cssWidth = canvas.parentElement.clientWidth || 640;
    width = Math.round(cssWidth * devicePixelRatio);
    height = Math.round(cssWidth * aspect * devicePixelRatio);
    canvas.style.height = `${Math.round(cssWidth * aspect)}px`;
  }
  if (canvas.width !== width) canvas.width = width;
  if (canvas.height !== height) canvas.height = height;
}

function showWarnings(box, warnings) {
  box.replaceChildren(
    ...warnings.map((text) => {
      const item = document.createElement("p");
      item.className = "warning";
      item.textContent = text;
      return item;
    }),
  );
}

function showPixel(element, [r, g, b], x, y, t) {
  const swatch = document.createElement("span");
  swatch.className = "swatch";
  swatch.style.background = `rgb(${r}, ${g}, ${b})`;
  const unit = (value) => (value / 255).toFixed(3);
  element.replaceChildren(swatch, t("inspector.pixel", { x, y, r, g, b, rf: unit(r), gf: unit(g), bf: unit(b) }));
}

// The stencil view's key: each value's colour and how many pixels hold it.
function showStencilLegend(legend, counts, t) {
  legend.hidden = !counts;
  if (!counts) return;
  const title = document.createElement("span");
  title.textContent = t("legend.stencil");
  const items = STENCIL_PALETTE.map(([r, g, b], value) => {
    const item = document.createElement("span");
    item.className = counts[value] ? "legend-item" : "legend-item empty";
    const swatch = document.createElement("span");
    swatch.className = "swatch";
    swatch.style.background = `rgb(${r}, ${g}, ${b})`;
    const name = value === STENCIL_PALETTE.length - 1 ? `≥ ${value}` : String(value);
    item.append(swatch, t("legend.stencil-value", { value: name, pixels: counts[value].toLocaleString() }));
    return item;
  });
  legend.replaceChildren(title, ...items);
}

function showLabels(overlay, frames, canvas, t) {
  const labelled = frames.filter((frame) => frame.label);
  overlay.replaceChildren(
    ...labelled.map((frame) => {
      const label = document.createElement("span");
      label.textContent = t(frame.label);
      label.style.left = `${(100 * frame.viewport[0]) / canvas.width}%`;
      label.style.width = `${(100 * frame.viewport[2]) / canvas.width}%`;
      return label;
    }),
  );
}
