// Errors a student can act on: each carries a catalog key and the values for its message.
export class DemoError extends Error {
  constructor(key, values = {}, detail = "") {
    super(`${key}: ${JSON.stringify(values)} ${detail}`);
    this.key = key;
    this.values = values;
    this.detail = detail; // shown verbatim (a shader log, a stack)
  }
}

export function showError(element, error, t) {
  const known = error instanceof DemoError;
  const title = document.createElement("h2");
  title.textContent = t("error.title");
  const message = document.createElement("p");
  message.textContent = known ? t(error.key, error.values) : t("error.generic");
  const detail = document.createElement("pre");
  detail.textContent = known ? error.detail : String(error && (error.stack || error));
  element.replaceChildren(title, message, detail);
  element.hidden = false;
}
