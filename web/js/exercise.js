// Entry point of an exercise's page: the student's shader in a code editor, drawn
// live by the lesson's own module in place of the lesson's file. Nothing the
// student writes runs as JavaScript: it only ever reaches the GLSL compiler.
import { createGlslEditor } from "/vendor/editor/codemirror.mjs";
import { runDemo } from "./core/demo.js";
import { createTranslator } from "./core/i18n.js";
import { createExerciseBinding } from "./exerciseBinding.js";
import { poll } from "./core/poll.js";
import { followStage, stageElements } from "./stage.js";
import { showTiming } from "./timingChart.js";

const RECOMPILE_DELAY_MS = 400; // after the last keystroke
const LOG_LINE = /^(?:ERROR|WARNING):\s*(\d+):(\d+):\s*(.*)$/;

const pageData = JSON.parse(document.getElementById("page-data").textContent);
const { exercise } = pageData;
const t = createTranslator(pageData.messages);
const shaderUrl = `/static/${exercise.shader}`;
// Work in progress is kept in this browser, per exercise: it survives a reload.
const storageKey = `realismo-visual:exercise:${exercise.id}`;
const initial = localStorage.getItem(storageKey) ?? exercise.starter;
// What reaches the student's shader is what reaches it in the grader.
const shader = (source) => ({ url: shaderUrl, source, uniforms: exercise.uniforms });

const lesson = await import(pageData.module);
// The stage follows every frame, and so, with timing=on, does what each pass costs.
const follow = (params, info) => {
  followStage(pageData, lesson, t, params, info);
  showTiming(info.timing, t);
};
const demo = await runDemo(lesson, pageData, stageElements(), follow,
  { editable: true, binding: createExerciseBinding(), shader: shader(initial) });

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
  try {
    await demo.useShader(shader(text));
    showProblems(null);
  } catch (error) {
    showProblems(error);
  }
  // What the canvas and the list now show: tests wait for it instead of a time.
  window.exerciseCompiled = text;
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

// The reference: the solution drawn by the server in one grading configuration. «Show
// this configuration» puts the canvas in the same state and size, so the difference
// (|canvas − reference|, brightened 4 times) compares like with like.
const DIFFERENCE_GAIN = 4;
const configSelect = document.getElementById("exercise-config");
const referenceImage = document.getElementById("exercise-reference-image");
const differenceToggle = document.getElementById("exercise-difference");
const differenceCanvas = document.getElementById("exercise-difference-canvas");
const caption = document.getElementById("exercise-reference-caption");
const [gradingWidth, gradingHeight] = exercise.size;

const referenceUrl = (index) => `/api/exercises/${exercise.id}/reference/${index}.png`;
function showReference() {
  referenceImage.src = referenceUrl(configSelect.value);
  caption.textContent = t("exercise.reference.caption", { index: Number(configSelect.value) + 1 });
  updateDifference();
}
// Rendered by a grader on first use: only asked for once the student opens the section.
const referenceSection = document.getElementById("exercise-reference");
referenceSection.addEventListener("toggle", () => {
  if (referenceSection.open && !referenceImage.getAttribute("src")) showReference();
});
configSelect.addEventListener("change", showReference);
document.getElementById("exercise-show-config").addEventListener("click", async () => {
  await demo.load({ ...exercise.configs[configSelect.value], width: gradingWidth, height: gradingHeight });
  updateDifference();
});
differenceToggle.addEventListener("change", updateDifference);
referenceImage.addEventListener("load", updateDifference);
referenceImage.addEventListener("error", () => {
  caption.textContent = t("exercise.reference.unavailable");
});

function updateDifference() {
  differenceCanvas.hidden = !differenceToggle.checked;
  if (!differenceToggle.checked || !referenceImage.complete || !referenceImage.naturalWidth) return;
  const shot = demo.snapshot();
  if (shot.width !== gradingWidth || shot.height !== gradingHeight) {
    caption.textContent = t("exercise.reference.other-size");
    return;
  }
  const context = differenceCanvas.getContext("2d");
  context.drawImage(referenceImage, 0, 0);
  const reference = context.getImageData(0, 0, gradingWidth, gradingHeight);
  const mine = Uint8Array.from(atob(shot.rgba), (char) => char.charCodeAt(0));
  for (let i = 0; i < reference.data.length; i += 4) {
    for (let channel = 0; channel < 3; channel++) {
      reference.data[i + channel] = Math.min(255, DIFFERENCE_GAIN * Math.abs(reference.data[i + channel] - mine[i + channel]));
    }
    reference.data[i + 3] = 255;
  }
  context.putImageData(reference, 0, 0);
}

// «Entregar»: the server grades the code (never the browser): queue position and
// progress while it waits, then the score and, per configuration, the student's
// image, the reference and where they differ.
const submitButton = document.getElementById("exercise-submit");
const submitStatus = document.getElementById("exercise-submit-status");
const submitProgress = document.getElementById("exercise-submit-progress");
const resultBox = document.getElementById("exercise-result");
// Polled every half second near the front of the queue, less often further back (each
// place ahead adds a quarter of a second, up to 5 s): sixty students polling twice a
// second cost the graders' machine a sixth of its grading speed in a burst.
const POLL_MS = 500;
const POLL_MS_PER_PLACE = 250;
const POLL_MS_MAX = 5000;
const pollDelay = (body) =>
  body.status === "queued" ? Math.min(POLL_MS_MAX, POLL_MS + POLL_MS_PER_PLACE * body.position) : POLL_MS;

// Who submits. A signed-in student's submission counts for their class, under its settings
// (the server judges them: this only says them); an anonymous visitor's grade is theirs alone.
const { student } = pageData;
const submitter = document.getElementById("exercise-submitter");
showSubmitter();

function showSubmitter() {
  const lines = student ? studentLines(student) : [t("exercise.anonymous.not-kept")];
  const parts = lines.map((text) => {
    const line = document.createElement("p");
    line.textContent = text;
    return line;
  });
  if (!student) {
    const join = document.createElement("a");
    join.href = `/join?lang=${pageData.lang}`;
    join.textContent = t("exercise.anonymous.join");
    parts[0].append(" ", join);
  }
  submitter.replaceChildren(...parts);
}

function studentLines({ name, settings }) {
  const lines = [t("exercise.student.as", { name })];
  if (!settings.open) lines.push(t("submission.closed"));
  else if (settings.opens) lines.push(t("submission.not-yet", { opens: settings.opens }));
  const { deadline, latePolicy, penaltyPercent: percent } = settings;
  lines.push(deadline ? t(`exercise.student.policy.${latePolicy}`, { deadline, percent }) : `${t("exercise.student.no-deadline")}.`);
  lines.push(settings.maxAttempts === null
    ? t("exercise.student.attempts-unlimited", { used: settings.attemptsUsed })
    : t("exercise.student.attempts", { used: settings.attemptsUsed, max: settings.maxAttempts }));
  return lines;
}

submitButton.addEventListener("click", async () => {
  submitButton.disabled = true;
  resultBox.replaceChildren();
  try {
    const response = await fetch(`/api/exercises/${exercise.id}/submissions`, {
      method: "POST",
      // A student's session cookie alone is not enough: another site could make the browser send it.
      headers: { "Content-Type": "application/json", ...(student && { "X-CSRF-Token": student.csrf }) },
      body: JSON.stringify({ source: editor.text() }),
    });
    const body = await response.json().catch(() => ({}));
    // A full queue (429: this student's, 503: everyone's) says why and when to try again; the
    // class's settings (403: closed, not yet open, too late, no attempts left) say why not.
    if (!response.ok && body.message) throw new Error(t(body.message.key, body.message.values));
    if (!response.ok) throw new Error(body.detail ?? `HTTP ${response.status}`);
    if (body.kept) {
      student.settings.attemptsUsed += 1;
      showSubmitter();
    }
    await followSubmission(body.id);
  } catch (error) {
    submitStatus.textContent = t("exercise.submit.failed", { detail: error.message });
  } finally {
    submitButton.disabled = false;
    submitProgress.hidden = true;
  }
});

async function followSubmission(id) {
  const answer = await poll(`/api/submissions/${id}`, {
    done: (body) => body.status === "done", delay: pollDelay, onWaiting: showWaiting,
  });
  showResult(answer);
}

// Queued (how many are ahead) or grading (how far it has got).
function showWaiting(body) {
  submitProgress.hidden = false;
  if (body.status === "queued") {
    submitProgress.removeAttribute("value"); // indeterminate while it waits
    submitStatus.textContent = t("exercise.submit.queued", { position: body.position + 1 });
  } else {
    submitProgress.value = body.progress ?? 0;
    submitStatus.textContent = t("exercise.submit.grading", { percent: Math.round(100 * (body.progress ?? 0)) });
  }
}

function showResult({ result, images, late, penalty_percent: percent }) {
  const verdict = result.passed ? t("exercise.submit.passed") : t("exercise.submit.not-passed");
  const status = t(`exercise.submit.status.${result.status}`, { score: result.score, verdict });
  // Before the status, which may end by pointing at the compiler's log under it.
  submitStatus.textContent = late ? `${lateNote(result.score, percent)} ${status}` : status;
  const parts = [];
  if (result.log) {
    const log = document.createElement("pre");
    log.className = "grading-log";
    log.textContent = result.log;
    parts.push(log);
  }
  const listed = result.configs.filter((config) => !config.hidden).length;
  result.configs.forEach((config, index) => {
    const figure = document.createElement("figure");
    figure.className = "graded-config";
    const heading = document.createElement("figcaption");
    // A hidden configuration shows its images, size and score, never its parameters.
    const [width, height] = config.hidden ? config.size ?? exercise.size : exercise.size;
    const name = config.hidden
      ? t("exercise.submit.hidden", { number: index - listed + 1, width, height })
      : t("exercise.submit.listed", { index: index + 1 });
    heading.textContent = t("exercise.submit.config", { config: name, score: Math.round(config.score), flip: config.flip.toFixed(4) });
    figure.append(heading);
    // An old result whose PNGs were pruned (`python -m server.admin prune`) keeps only its scores.
    if (!images[index]) {
      const note = document.createElement("p");
      note.textContent = t("exercise.submit.pruned");
      figure.append(note);
    } else {
      for (const kind of ["image", "reference", "heatmap"]) {
        const image = document.createElement("img");
        image.src = images[index][kind];
        image.alt = t(`exercise.submit.${kind}`, { config: name });
        image.width = width;
        image.height = height;
        figure.append(image);
      }
    }
    parts.push(figure);
  });
  resultBox.replaceChildren(...parts);
}

// The score is the grader's; the penalty is taken off it, as the class's grades are.
function lateNote(score, percent) {
  if (!percent) return t("exercise.student.late");
  const after = (score * (100 - percent)) / 100;
  const shown = after.toLocaleString(pageData.lang, { maximumFractionDigits: 1 });
  return t("exercise.student.late-penalty", { before: score, after: shown, percent });
}
