// A lesson's ray-traced reference, its ground truth for the view shown: the server
// computes it for the view's camera (server/references/routes.py: SSAO's occlusion,
// shadow mapping's area-light visibility) and caches it; the page asks until it is
// there, showing the progress, then uploads it into a texture its shaders read.
import { poll } from "./poll.js";

// The server ray-traces at most this many pixels on the longest side (the lesson's
// shader stretches it over the view): the default view's reference stays under 30 s.
export const REFERENCE_MAX_SIDE = 384;
const REFERENCE_POLL_MS = 400;

// None asked for yet: a 1×1 texture stands in for the image.
export function createReference(gl) {
  const texture = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, texture);
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, 1, 1, 0, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
  gl.bindTexture(gl.TEXTURE_2D, null);
  return { url: null, asking: null, status: "idle", progress: 0, texture, pixels: null, stats: null };
}

// The lesson's dispose(): the question in flight is aborted, so no answer ever goes
// into the deleted texture.
export function deleteReference(gl, reference) {
  reference.asking?.abort();
  gl.deleteTexture(reference.texture);
}

// The URL of this view's reference at `route`: its camera, its size (at most
// REFERENCE_MAX_SIDE pixels a side) and the lesson's own `parameters`.
export function referenceUrl(route, frame, parameters) {
  const [, , width, height] = frame.viewport;
  const scale = Math.min(1, REFERENCE_MAX_SIDE / Math.max(width, height));
  const numbers = (matrix) => Array.from(matrix, (value) => Number(value.toFixed(6))).join(",");
  const query = new URLSearchParams({
    view: numbers(frame.view), projection: numbers(frame.projection),
    width: String(Math.max(16, Math.round(width * scale))), height: String(Math.max(16, Math.round(height * scale))),
    ...Object.fromEntries(Object.entries(parameters).map(([name, value]) => [name, String(value)])),
  });
  return `${route}?${query}`;
}

// Asks for the reference at `url`, unless it is the one already asked for; the
// question for another view is aborted. redraw() follows every change.
export function requestReference(gl, reference, url, redraw) {
  if (reference.url === url) return;
  reference.asking?.abort();
  const asking = new AbortController();
  Object.assign(reference, { url, asking, status: "queued", progress: 0, pixels: null, stats: null, detail: "", retryAfter: 0 });
  fetchReference(gl, reference, url, asking.signal, redraw).catch((error) => {
    if (asking.signal.aborted) return;
    Object.assign(reference, { status: "failed", detail: String(error.message ?? error) });
    redraw();
  });
}

async function fetchReference(gl, reference, url, signal, redraw) {
  const answer = await poll(url, {
    done: (body) => body.status === "done" || body.status === "failed",
    delay: () => REFERENCE_POLL_MS,
    onWaiting(body) {
      Object.assign(reference, { status: body.status, progress: body.progress ?? 0 });
      redraw(); // the progress shows under the canvas
    },
    onBusy(retryAfter) { // too many references pending on the server
      Object.assign(reference, { status: "busy", progress: 0, retryAfter });
      redraw();
    },
    signal,
  });
  if (answer.status === "failed") {
    Object.assign(reference, { status: "failed", detail: answer.detail ?? "" });
  } else { // "done" here only once the image is on the GPU
    const image = await fetch(answer.image, { signal }).then((response) => response.blob());
    const bitmap = await createImageBitmap(image, { premultiplyAlpha: "none", colorSpaceConversion: "none" });
    signal.throwIfAborted();
    const pixels = uploadReference(gl, reference.texture, bitmap);
    Object.assign(reference, { status: "done", progress: 1, pixels, seconds: answer.seconds });
  }
  redraw();
}

// The PNG into `texture`, one reference pixel per texel (NEAREST); its pixels are
// returned for the statistics (referenceStatistics.js).
function uploadReference(gl, texture, bitmap) {
  const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
  const context = canvas.getContext("2d");
  context.drawImage(bitmap, 0, 0);
  const pixels = context.getImageData(0, 0, bitmap.width, bitmap.height);
  gl.bindTexture(gl.TEXTURE_2D, texture);
  gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, true); // PNG rows go top to bottom, GL's bottom to top
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
  gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
  gl.bindTexture(gl.TEXTURE_2D, null);
  return pixels;
}

// What info() says of it, with the statistics once view=error has compared.
export function referenceInfo({ url, status, progress, detail, seconds, retryAfter, pixels, stats }) {
  return { url, status, progress, detail, seconds, retryAfter, size: pixels ? [pixels.width, pixels.height] : null, ...(stats ?? {}) };
}

// The status line for it (`reference` as info() gives it): failed, busy, how far
// the server has got, or when it came and its size, in the lesson's own messages
// (`messages`: the keys of failed {detail}, busy {seconds}, computing {percent} and
// done {seconds, width, height}).
export function referenceStatus(reference, t, messages) {
  if (reference.status === "failed") return { text: t(messages.failed, { detail: reference.detail }) };
  if (reference.status === "busy") return { text: t(messages.busy, { seconds: reference.retryAfter }) };
  if (reference.status !== "done") {
    return { text: t(messages.computing, { percent: Math.round(100 * reference.progress) }), progress: reference.progress };
  }
  return { text: t(messages.done, { seconds: (reference.seconds ?? 0).toFixed(1), width: reference.size[0], height: reference.size[1] }) };
}
