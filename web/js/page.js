// Entry point of every lesson page: the same shape for all (three.js examples
// style): read the page data, load the lesson module, run the demo contract.
import katex from "/vendor/katex/katex.mjs";
import hljs from "/vendor/highlight/core.min.js";
import glsl from "/vendor/highlight/languages/glsl.min.js";
import javascript from "/vendor/highlight/languages/javascript.min.js";
import { runDemo } from "./core/demo.js";

const pageData = JSON.parse(document.getElementById("page-data").textContent);

hljs.registerLanguage("glsl", glsl);
hljs.registerLanguage("javascript", javascript);
document.querySelectorAll("code.listing").forEach((element) => hljs.highlightElement(element));

const renderTex = (element, tex) => katex.render(tex, element, { displayMode: true, throwOnError: false });
document.querySelectorAll("[data-tex]").forEach((element) => renderTex(element, element.dataset.tex));

const lesson = await import(`./lessons/${pageData.slug}.js`);

// The language link keeps the state; the live formula and the pipeline diagram
// follow the current parameters.
function followFrame(params) {
  const languageLink = document.querySelector("a.lang-switch");
  const query = new URLSearchParams(location.search);
  query.set("lang", languageLink.hreflang);
  languageLink.search = query.toString();

  const values = lesson.formulaValues?.(params) ?? {};
  document.querySelectorAll("[data-template]").forEach((element) => {
    renderTex(element, element.dataset.template.replace(/%(\w+)%/g, (_, name) => values[name] ?? name));
  });
  const stages = lesson.pipeline?.(params) ?? {};
  document.querySelectorAll("#pipeline-diagram .stage").forEach((group) => {
    const stage = stages[group.dataset.stage];
    const [first, second] = group.querySelectorAll(".state");
    first.textContent = stage?.lines[0] ?? "";
    second.textContent = stage?.lines[1] ?? "";
    group.classList.toggle("active", Boolean(stage));
    group.classList.toggle("wrong", Boolean(stage?.wrong));
  });
}

await runDemo(
  lesson,
  pageData,
  {
    canvas: document.getElementById("demo-canvas"),
    panel: document.getElementById("demo-panel"),
    warnings: document.getElementById("demo-warnings"),
    overlay: document.getElementById("demo-overlay"),
    error: document.getElementById("demo-error"),
  },
  followFrame,
);
