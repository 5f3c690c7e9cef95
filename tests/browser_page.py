"""A lesson page in the browser, seen only through the demo contract (window.demo)."""

from __future__ import annotations

import base64
from urllib.parse import parse_qs, parse_qsl, urlencode

import numpy as np

# Chromium's own notices that are not errors of the page.
IGNORED_CONSOLE = ("GPU stall due to ReadPixels",)

# In place of a load, demo.load(values): the schema's defaults, then `values`, in one
# frame. Only on a page that still shows `slug` as a load left it: no language in the
# URL, no warning, no error, nothing scrolled or focused. Resolves false when the page
# does not qualify or load() refuses a value: an invalid or unknown parameter must go
# through the URL, which warns about it.
SET_IN_PLACE = """async ({ slug, values }) => {
    const demo = window.demo;
    if (location.pathname !== `/demos/${slug}` || new URLSearchParams(location.search).has("lang") || !demo?.ready
        || document.querySelector("#demo-warnings .warning") || !document.getElementById("demo-error").hidden
        || window.scrollX || window.scrollY || document.activeElement !== document.body) return false;
    return demo.ready.then(() => demo.load(values)).then(() => true, () => false);
}"""


class DemoPage:
    """One page of the worker's browser context, which consecutive tests share (see open)."""

    def __init__(self, browser_context, base_url: str):
        self.browser_context = browser_context
        self.base_url = base_url
        self.page = None
        self.renew()

    def renew(self) -> None:
        """A new page in place of this one: nothing the old one loaded, routed, recorded
        or held down (a key, a mouse button) survives."""
        if self.page is not None:
            self.page.close()
        self.problems: list[str] = []
        self.page = self.browser_context.new_page()
        self.page.on("console", self._on_console)
        self.page.on("pageerror", lambda error: self.problems.append(f"page error: {error}"))

    def _on_console(self, message) -> None:
        if message.type in ("error", "warning") and not any(text in message.text for text in IGNORED_CONSOLE):
            if message.type == "error" or "[shader]" in message.text:
                self.problems.append(f"console {message.type}: {message.text}")

    def open(
        self, slug: str, query: str | dict = "", *, width: int = 240, height: int = 180, fresh: bool = False
    ) -> "DemoPage":
        """Shows the lesson (`slug`; `<slug>/beyond`, its page beyond the lecture) at a small
        fixed size and waits for its complete frame. A page already showing the lesson gets
        every parameter by one demo.load() (SET_IN_PLACE) instead of a load (0.8 s) when
        the query names each valid parameter once; `fresh`
        forces the load, for tests of what loading does (the URL, warnings, language) or
        of the page as loaded (accessibility, keyboard focus)."""
        if isinstance(query, dict):
            query = urlencode(query)
        given = parse_qs(query)
        size = {name: value for name, value in (("width", width), ("height", height)) if name not in given}
        pairs = parse_qsl(query, keep_blank_values=True)
        in_place = not fresh and len(dict(pairs)) == len(pairs)  # a repeated name warns
        if not (in_place and self.page.evaluate(SET_IN_PLACE, {"slug": slug, "values": {**size, **dict(pairs)}})):
            self.page.goto(f"{self.base_url}/demos/{slug}?{'&'.join(part for part in (urlencode(size), query) if part)}")
            self.page.wait_for_function("() => window.demo !== undefined && window.demo.ready !== null", timeout=30_000)
            self.page.evaluate("window.demo.ready.then(() => true)")
        self.context = self.page.evaluate(
            "() => ({ webgl2: demo.gl instanceof WebGL2RenderingContext, renderer: demo.renderer,"
            " stencilBits: demo.gl.getParameter(demo.gl.STENCIL_BITS), attributes: demo.gl.getContextAttributes() })")
        assert self.context["webgl2"], "the demo did not get a WebGL 2 context"
        assert "SwiftShader" in self.context["renderer"], f"unexpected renderer {self.context['renderer']}"
        return self

    def set(self, **params) -> None:
        self.page.evaluate("params => window.demo.set(params)", params)

    def reset(self) -> None:
        self.page.evaluate("() => window.demo.reset()")

    def info(self) -> dict:
        return self.page.evaluate("() => window.demo.info()")

    def params(self) -> dict:
        return self.page.evaluate("() => window.demo.params")

    def snapshot(self) -> np.ndarray:
        shot = self.page.evaluate("() => window.demo.snapshot()")
        rgba = np.frombuffer(base64.b64decode(shot["rgba"]), dtype=np.uint8)
        image = rgba.reshape(shot["height"], shot["width"], 4)
        assert_not_blank(image)
        return image

    def warnings(self) -> list[str]:
        return self.page.locator("#demo-warnings .warning").all_inner_texts()

    def gl_error(self) -> int:
        return self.page.evaluate("() => (window.demo ? window.demo.gl.getError() : 0)")

    def assert_clean(self) -> None:
        assert self.gl_error() == 0, "gl.getError() reported an error"
        assert not self.problems, "\n".join(self.problems)


def assert_not_blank(image: np.ndarray) -> None:
    colours = np.unique(image.reshape(-1, 4), axis=0)
    assert len(colours) > 16, f"the image is (nearly) blank: {len(colours)} distinct colours"
