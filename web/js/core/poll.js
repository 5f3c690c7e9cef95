// Asking the server again and again for something it computes or queues (the SSAO
// lesson's ray-traced reference, an exercise's grade) until it is there.

// `ms` milliseconds, cut short (rejecting with the signal's reason) once `signal` aborts.
export function wait(ms, signal) {
  return new Promise((resolve, reject) => {
    signal?.throwIfAborted();
    const stop = () => {
      clearTimeout(timer);
      reject(signal.reason);
    };
    const timer = setTimeout(() => {
      signal?.removeEventListener("abort", stop);
      resolve();
    }, ms);
    signal?.addEventListener("abort", stop, { once: true });
  });
}

// GET `url` until `done(body)`, then resolve with that body. Each answer before it
// (a 202 or a 200 still on its way) goes to onWaiting(body), and the next question
// waits delay(body) ms. A 503 with Retry-After is the server busy for now, not a
// failure: onBusy(seconds), then ask again that many seconds later (Number(null) is
// 0, so a 503 without the header fails). Any other error rejects with the answer's
// `detail`. Aborting `signal` (a dispose(), a question no longer wanted) stops the
// fetch or the wait in progress and rejects with its reason.
export async function poll(url, { done, delay, onWaiting = () => {}, onBusy = () => {}, signal } = {}) {
  for (;;) {
    const response = await fetch(url, { signal });
    const body = await response.json().catch(() => ({}));
    signal?.throwIfAborted();
    const retryAfter = response.status === 503 ? Number(response.headers.get("Retry-After")) : 0;
    if (retryAfter > 0) {
      onBusy(retryAfter);
      await wait(1000 * retryAfter, signal);
      continue;
    }
    if (!response.ok) throw new Error(body.detail ?? `HTTP ${response.status}`);
    if (done(body)) return body;
    onWaiting(body);
    await wait(delay(body), signal);
  }
}
