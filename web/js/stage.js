// What every page with a demo shares around its canvas (server/templates/partials/
// stage.html): the elements runDemo draws into, and what follows each frame.

export function stageElements() {
  return {
    canvas: document.getElementById("demo-canvas"),
    panel: document.getElementById("demo-panel"),
    warnings: document.getElementById("demo-warnings"),
    overlay: document.getElementById("demo-overlay"),
    error: document.getElementById("demo-error"),
    inspector: document.getElementById("demo-pixel"),
    legend: document.getElementById("demo-legend"),
  };
}

// A link to another page that shows this state: the page's query (the URL follows every
// change, web/js/core/demo.js), in the language `lang`.
export function keepState(link, lang) {
  const query = new URLSearchParams(location.search);
  query.set("lang", lang);
  link.search = query.toString();
}

// The language link keeps the state; the status line, the progress bar and the
// canvas's text alternative follow the current parameters.
export function followStage(pageData, lesson, t, params, info) {
  const languageLink = document.querySelector("a.lang-switch");
  keepState(languageLink, languageLink.hreflang);

  // The status line: the lesson's own (a draw order, a server computation's progress), if any.
  const status = document.getElementById("demo-status");
  const lessonStatus = info.error === undefined ? lesson.status?.(params, info, t) : null;
  status.textContent = lessonStatus?.text ?? "";
  const progress = document.getElementById("demo-progress");
  progress.hidden = lessonStatus?.progress === undefined;
  if (!progress.hidden) progress.value = lessonStatus.progress;
  describeCanvas(pageData, t, params);
}

// The canvas's text alternative: the scene (from the template) and what the current
// parameters change in it: the buffer shown and every mistake switched on.
function describeCanvas(pageData, t, params) {
  const label = (param, value) => param.choices?.find((choice) => choice.value === value)?.label[pageData.lang] ?? String(value);
  const changed = pageData.demo.params.filter(
    (param) => (param.group === "mistakes" || param.name === "buffer" || param.name === "view") && params[param.name] !== param.default,
  );
  const parts = changed.map((param) => `${param.label[pageData.lang]}: ${label(param, params[param.name])}`);
  document.querySelector("#demo-description .state").textContent = parts.length
    ? `${t("canvas.changed")} ${parts.join("; ")}.`
    : t("canvas.correct");
}
