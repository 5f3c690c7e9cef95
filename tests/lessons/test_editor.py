"""The exercises' GLSL editor (/vendor/editor/codemirror.mjs, bundled from web/js/editor/entry.js),
driven in Chromium through its small API on a bare page of the live server."""

from __future__ import annotations

import pytest

SHADER = """#version 300 es
precision highp float;
uniform vec3 lightColor;
out vec4 fragmentColor;
void main() {
  float shade = 0.5;
  fragmentColor = vec4(lightColor * shade, 1.0);
}"""

# The editor between two buttons, on the server's origin (its own JSON page, emptied).
CREATE = """async (shader) => {
    const { createGlslEditor } = await import("/vendor/editor/codemirror.mjs");
    const parent = document.createElement("div");
    const after = document.createElement("button");
    after.id = "after";
    after.textContent = "after";
    document.body.replaceChildren(parent, after);
    window.changes = [];
    window.editor = createGlslEditor(parent, {
        doc: shader, label: "Shader de fragmentos", onChange: (text) => window.changes.push(text),
    });
}"""

# The colour of each whole word of the document as drawn (its text node's element), or null
# while any of `marked` is still bare text in its line: CodeMirror parses and highlights in
# slices after the editor is created, later still on a busy machine.
WORD_COLOURS = """(marked) => {
    const colours = {};
    const highlighted = new Set();
    const walker = document.createTreeWalker(document.querySelector(".cm-content"), NodeFilter.SHOW_TEXT);
    while (walker.nextNode()) {
        const element = walker.currentNode.parentElement;
        for (const word of walker.currentNode.textContent.match(/\\w+/g) ?? []) {
            if (word in colours) continue;
            colours[word] = getComputedStyle(element).color;
            if (!element.classList.contains("cm-line")) highlighted.add(word);
        }
    }
    return marked.every((word) => highlighted.has(word)) ? colours : null;
}"""
HIGHLIGHTED = ("float", "vec3", "vec4", "uniform", "precision", "void", "main")
HIGHLIGHT_TIMEOUT_MS = 30_000

LINE_MARKS = """(line) => ({
    range: document.querySelectorAll(".cm-content .cm-line")[line - 1].querySelector(".cm-lintRange-error") !== null,
    gutter: document.querySelectorAll(".cm-gutter-lint .cm-lint-marker-error").length,
})"""


@pytest.fixture
def page(browser_context, server_url):
    page = browser_context.new_page()
    problems: list[str] = []
    page.on("console", lambda message: message.type == "error" and problems.append(message.text))
    page.on("pageerror", lambda error: problems.append(str(error)))
    page.route("**/favicon.ico", lambda route: route.fulfill(status=204))  # a JSON page has no icon of its own
    page.goto(f"{server_url}/healthz")
    page.evaluate(CREATE, SHADER)
    yield page
    page.close()
    assert problems == []


def test_editing_marks_and_names(page):
    content = page.locator(".cm-content")
    assert content.get_attribute("aria-label") == "Shader de fragmentos"

    colours = page.wait_for_function(WORD_COLOURS, arg=list(HIGHLIGHTED), timeout=HIGHLIGHT_TIMEOUT_MS).json_value()
    plain = colours["shade"]  # a use of a variable: no highlighting
    for word in HIGHLIGHTED:
        assert colours[word] != plain, word
    assert colours["vec3"] == colours["float"] and colours["uniform"] == colours["precision"]

    page.evaluate("editor.focus()")
    page.keyboard.press("Control+End")
    page.keyboard.type("\n// x")
    assert page.evaluate("editor.text()") == SHADER + "\n// x"
    assert page.evaluate("changes.at(-1)") == SHADER + "\n// x"
    page.keyboard.press("Control+z")
    assert page.evaluate("editor.text()") == SHADER

    # Tab indents (two spaces, as in web/shaders/); Escape then Tab leaves the editor for the next control.
    page.keyboard.press("Control+Home")
    page.keyboard.press("Tab")
    assert page.evaluate("editor.text()").startswith("  #version")
    page.keyboard.press("Escape")
    page.keyboard.press("Tab")
    assert page.evaluate("document.activeElement.id") == "after"

    page.evaluate("(text) => editor.setText(text)", SHADER)
    assert page.evaluate("changes.at(-1)") == SHADER

    page.evaluate("editor.setErrors([{ line: 2, message: 'x' }])")
    assert page.evaluate(LINE_MARKS, 2) == {"range": True, "gutter": 1}
    assert page.evaluate(LINE_MARKS, 3)["range"] is False
    page.evaluate("editor.setErrors([])")
    assert page.evaluate(LINE_MARKS, 2) == {"range": False, "gutter": 0}
