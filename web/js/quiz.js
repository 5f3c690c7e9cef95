// A lesson's quiz: each answer is posted and checked on the server, which only then says
// whether it was right and why (server/quizzes/routes.py). Without this script the forms post
// themselves and the page comes back with the verdict.
const { lesson, csrf } = JSON.parse(document.getElementById("quiz-data").textContent);
const lang = document.documentElement.lang;

// The quiz's own texts (web/quizzes/) and messages may hold <code>; a server's error is plain text.
function paragraph(text, className, { html = true } = {}) {
  const element = document.createElement("p");
  if (className) element.className = className;
  element[html ? "innerHTML" : "textContent"] = text;
  return element;
}

for (const form of document.querySelectorAll("form.quiz-item")) {
  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    const data = new FormData(form);
    const body = form.dataset.kind === "choice" ? { choice: data.get("choice") } : { text: data.get("text") };
    const verdict = form.querySelector(".quiz-verdict");
    const button = form.querySelector("button");
    button.disabled = true;
    try {
      const response = await fetch(`/api/quizzes/${lesson}/items/${form.dataset.item}/answer?lang=${lang}`, {
        method: "POST",
        headers: { "Content-Type": "application/json", ...(csrf ? { "X-CSRF-Token": csrf } : {}) },
        body: JSON.stringify(body),
      });
      const answer = await response.json();
      if (!response.ok) throw new Error(answer.detail ?? `HTTP ${response.status}`);
      const shown = form.dataset.kind === "choice"
        ? [paragraph(form.dataset[answer.correct ? "right" : "wrong"].replace("{right}", answer.right),
          answer.correct ? "quiz-right" : "quiz-wrong"), paragraph(answer.explanation)]
        : [paragraph(form.dataset.modelAnswer), paragraph(answer.model_answer)];
      shown.push(paragraph(form.dataset[answer.kept ? "kept" : "notKept"], "quiz-kept"));
      verdict.replaceChildren(...shown);
    } catch (error) {
      verdict.replaceChildren(paragraph(form.dataset.failed.replace("{detail}", error.message), "warning",
        { html: false }));
    } finally {
      button.disabled = false;
    }
  });
}
