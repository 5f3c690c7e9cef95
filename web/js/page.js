// Entry point of every lesson page: the same shape for all (three.js examples
// style): read the page data, load the lesson module, run the demo contract.
import katex from "/vendor/katex/katex.mjs";
import hljs from "/vendor/highlight/core.min.js";
import glsl from "/vendor/highlight/languages/glsl.min.js";
import javascript from "/vendor/highlight/languages/javascript.min.js";
import { runDemo } from "./core/demo.js";
import { DemoError, showError } from "./core/errors.js";
import { createTranslator } from "./core/i18n.js";
import { defaults } from "./core/params.js";
import { createExerciseBinding } from "./exerciseBinding.js";
import { followStage, keepState, stageElements } from "./stage.js";
import { showTiming } from "./timingChart.js";

const pageData = JSON.parse(document.getElementById("page-data").textContent);
const t = createTranslator(pageData.messages);
const errorBox = document.getElementById("demo-error");

hljs.registerLanguage("glsl", glsl);
hljs.registerLanguage("javascript", javascript);
document.querySelectorAll("code.listing").forEach((element) => hljs.highlightElement(element));

const renderTex = (element, tex) => katex.render(tex, element, { displayMode: true, throwOnError: false });
document.querySelectorAll("[data-tex]").forEach((element) => renderTex(element, element.dataset.tex));

// The module its manifest names (web/js/lessons/<slug>.toml, read by server/lessons/catalog.py).
let lesson;
try {
  lesson = await import(pageData.module);
} catch (error) {
  showError(errorBox, new DemoError("error.load", { file: pageData.module, status: error.message }), t);
  throw error;
}

// A lesson with a page beyond the lecture (its manifest's [beyond]): the links between the
// two pages keep the state, and the lesson page's note shows while the state uses what
// only the other page explains: one of its parameters off its default, or one of its choices.
function followBeyond(params) {
  const beyond = pageData.demo.beyond;
  if (!beyond) return;
  const otherPage = location.pathname === beyond.url ? pageData.demo.url : beyond.url;
  document.querySelectorAll("a[href]").forEach((link) => {
    if (link.pathname === otherPage) keepState(link, pageData.lang);
  });
  const note = document.getElementById("beyond-note");
  if (!note) return;
  const lecture = defaults(pageData.demo.params);
  note.hidden = !(
    beyond.params.some((name) => params[name] !== lecture[name]) ||
    Object.entries(beyond.choices).some(([name, values]) => values.includes(params[name]))
  );
}

// The stage follows every frame (web/js/stage.js); so do the live formulas, the
// pipeline diagram, the links to the page beyond the lecture and, with timing=on, what
// each pass costs (web/js/timingChart.js).
function followFrame(params, info) {
  followStage(pageData, lesson, t, params, info);
  followBeyond(params);
  showTiming(info.timing, t);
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

// The binding: a grader, or a test, may draw another shader with demo.useShader() here.
await runDemo(lesson, pageData, stageElements(), followFrame, { binding: createExerciseBinding() });
