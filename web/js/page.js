// Entry point of every lesson page: the same shape for all (three.js examples
// style): read the page data, load the lesson module, run the demo contract.
import katex from "/vendor/katex/katex.mjs";
import hljs from "/vendor/highlight/core.min.js";
import glsl from "/vendor/highlight/languages/glsl.min.js";
import javascript from "/vendor/highlight/languages/javascript.min.js";
import { runDemo } from "./core/demo.js";
import { DemoError, showError } from "./core/errors.js";
import { createTranslator } from "./core/i18n.js";

const pageData = JSON.parse(document.getElementById("page-data").textContent);
const t = createTranslator(pageData.messages);
const errorBox = document.getElementById("demo-error");

hljs.registerLanguage("glsl", glsl);
hljs.registerLanguage("javascript", javascript);
document.querySelectorAll("code.listing").forEach((element) => hljs.highlightElement(element));

const renderTex = (element, tex) => katex.render(tex, element, { displayMode: true, throwOnError: false });
document.querySelectorAll("[data-tex]").forEach((element) => renderTex(element, element.dataset.tex));

const lessonUrl = `./lessons/${pageData.slug}.js`;
let lesson;
try {
  lesson = await import(lessonUrl);
} catch (error) {
  showError(errorBox, new DemoError("error.load", { file: `js/lessons/${pageData.slug}.js`, status: error.message }), t);
  throw error;
}

// The language link keeps the state; the status line, the live formula and the
// pipeline diagram follow the current parameters.
function followFrame(params, info) {
  const languageLink = document.querySelector("a.lang-switch");
  const query = new URLSearchParams(location.search);
  query.set("lang", languageLink.hreflang);
  languageLink.search = query.toString();

  const status = document.getElementById("demo-status");
  status.textContent = info.drawOrder
    ? `${t("status.draw-order")} ${info.drawOrder.map((name) => t(`object.${name}`)).join(" → ")}`
    : "";
  describeCanvas(params);
  const values = lesson.formulaValues?.(params) ?? {};
  document.querySelectorAll("[data-template]").forEach((element) => {
    const tex = element.dataset.template.replace(/%(\w+)%/g, (_, name) => values[name] ?? name);
    if (element.dataset.shown !== tex) renderTex(element, tex); // typesetting every animated frame would be waste
    element.dataset.shown = tex;
  });
  const stages = lesson.pipeline?.(params, t) ?? {};
  document.querySelectorAll("#pipeline-diagram .stage").forEach((group) => {
    const stage = stages[group.dataset.stage];
    const [first, second] = group.querySelectorAll(".state");
    first.textContent = stage?.lines[0] ?? "";
    second.textContent = stage?.lines[1] ?? "";
    group.classList.toggle("active", Boolean(stage));
    group.classList.toggle("wrong", Boolean(stage?.wrong));
  });
}

// The canvas's text alternative: the scene (from the template) and what the current
// parameters change in it: the buffer shown and every mistake switched on.
function describeCanvas(params) {
  const label = (param, value) => param.choices?.find((choice) => choice.value === value)?.label[pageData.lang] ?? String(value);
  const changed = pageData.demo.params.filter(
    (param) => (param.group === "mistakes" || param.name === "buffer" || param.name === "view") && params[param.name] !== param.default,
  );
  const parts = changed.map((param) => `${param.label[pageData.lang]}: ${label(param, params[param.name])}`);
  document.querySelector("#demo-description .state").textContent = parts.length
    ? `${t("canvas.changed")} ${parts.join("; ")}.`
    : t("canvas.correct");
}

await runDemo(
  lesson,
  pageData,
  {
    canvas: document.getElementById("demo-canvas"),
    panel: document.getElementById("demo-panel"),
    warnings: document.getElementById("demo-warnings"),
    overlay: document.getElementById("demo-overlay"),
    error: errorBox,
    inspector: document.getElementById("demo-pixel"),
    legend: document.getElementById("demo-legend"),
  },
  followFrame,
);
