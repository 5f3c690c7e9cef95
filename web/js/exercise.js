// Entry point of an exercise's page: the student's shader in a code editor, drawn
// live by the lesson's own module in place of the lesson's file. Nothing the
// student writes runs as JavaScript: it only ever reaches the GLSL compiler.
import { createGlslEditor } from "/vendor/editor/codemirror.mjs";
import { runDemo } from "./core/demo.js";
import { createTranslator } from "./core/i18n.js";
import { shaderOverrides } from "./core/program.js";
import { followStage, stageElements } from "./stage.js";

const RECOMPILE_DELAY_MS = 400; // after the last keystroke
const LOG_LINE = /^(?:ERROR|WARNING):\s*(\d+):(\d+):\s*(.*)$/;

const pageData = JSON.parse(document.getElementById("page-data").textContent);
const { exercise } = pageData;
const t = createTranslator(pageData.messages);
const shaderUrl = `/static/${exercise.shader}`;
// Work in progress is kept in this browser, per exercise: it survives a reload.
const storageKey = `realismo-visual:exercise:${exercise.id}`;
const initial = localStorage.getItem(storageKey) ?? exercise.starter;
shaderOverrides.set(shaderUrl, initial);

const lesson = await import(`./lessons/${pageData.slug}.js`);
const follow = (params, info) => followStage(pageData, lesson, t, params, info);
const demo = await runDemo(lesson, pageData, stageElements(), follow, { editable: true });

const problemList = document.getElementById("exercise-problems");
let timer = null;
const editor = createGlslEditor(document.getElementById("exercise-editor"), {
  doc: initial,
  label: t("exercise.editor", { file: exercise.shader }),
  onChange(text) {
    localStorage.setItem(storageKey, text);
    clearTimeout(timer);
    timer = setTimeout(() => recompile(text), RECOMPILE_DELAY_MS);
  },
});
showProblems(demo.error);

document.getElementById("exercise-reset").addEventListener("click", () => {
  localStorage.removeItem(storageKey);
  editor.setText(exercise.starter);
});

async function recompile(text) {
  shaderOverrides.set(shaderUrl, text);
  try {
    await demo.reload();
    showProblems(null);
  } catch (error) {
    showProblems(error);
  }
}

// The compiler's and linker's messages: each one of the student's file on its line
// in the editor, and all of them listed under it (the canvas shows the error too).
function showProblems(error) {
  const messages = error ? logMessages(error) : [];
  editor.setErrors(messages.filter((message) => message.line !== null));
  problemList.replaceChildren(
    ...(error ? messages : [{ text: t("exercise.compiles") }]).map(({ text }) => {
      const item = document.createElement("li");
      item.textContent = text;
      return item;
    }),
  );
  problemList.classList.toggle("failing", Boolean(error));
}

// Source string 0 of the log is the student's file; 1, 2, … are files it includes.
function logMessages(error) {
  const ownFile = error.key === "error.shader" && error.values?.file === exercise.shader;
  const lines = String(error.detail ?? "").split("\n").map((line) => line.trim());
  const messages = lines.flatMap((line) => {
    const match = LOG_LINE.exec(line);
    if (!match) return [];
    const own = ownFile && match[1] === "0";
    const where = own ? t("exercise.line", { line: match[2] }) : t("exercise.included", { line: match[2] });
    return [{ line: own ? Number(match[2]) : null, message: match[3], text: `${where}: ${match[3]}` }];
  });
  return messages.length ? messages : [{ line: null, text: t(error.key ?? "error.generic", error.values ?? {}) }];
}
