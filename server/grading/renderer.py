"""A student's shader rendered by the lesson's own page, in a warm headless Chromium.

The grader opens `/demos/<lesson>` (the same module the students see, no second copy)
and answers the page's request for the exercise's shader file with the student's
source. Only GLSL comes from the student: the page and its JavaScript are the site's,
and every request the page makes goes through `route_request`, which lets through
only the lesson page itself, `/static/` and `/vendor/` of the site, and refuses the
rest (other origins, `/api/`, other pages, WebSockets).

A loaded page stays warm for the next configuration of the same source: a new
configuration is one `demo.set()` of every parameter (as the tests do), not a load.

A shader that loops forever hangs SwiftShader in the GPU process, which every page of
the browser shares: measured, closing the page returns at once but the next page's
load never finishes. So a render that times out replaces the whole browser: its
process tree is killed (SIGKILL, by the ids of the browser launched with this
renderer's marker) and a new one is launched.
"""

from __future__ import annotations

import base64
import hashlib
import os
import signal
import threading
import uuid
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import urlencode, urlsplit

import numpy as np
from playwright.sync_api import Error as PlaywrightError
from playwright.sync_api import Page, Playwright, Route, sync_playwright
from playwright.sync_api import TimeoutError as PlaywrightTimeout

from server.exercises import Exercise
from server.static import ROOT, WEB_DIR
from tools.browser import launch

RENDER_TIMEOUT = 8.0  # seconds for one render: a fresh page's load takes about 1 s, 2.5 s on a busy machine
ALLOWED_PREFIXES = ("/static/", "/vendor/")
# Everything a lesson's image depends on besides the exercise: the lesson code, its
# shaders and scenes, the parameters' defaults and the page.
RENDER_INPUTS = (WEB_DIR / "js", WEB_DIR / "shaders", WEB_DIR / "scenes", ROOT / "server" / "catalog.py",
                 ROOT / "server" / "templates")

# The page loaded: its first complete frame drawn, or the lesson's error shown (a shader
# that does not compile or link). Polled every animation frame by wait_for_function.
LOADED_SNAPSHOT = """() => {
    const box = document.getElementById("demo-error");
    if (box && !box.hidden) return { log: box.innerText };
    const ready = window.demo?.ready;
    return ready && ready.then(() => ({ shot: window.demo.snapshot() }), () => ({ log: box.innerText }));
}"""

# Another configuration on a loaded page: every parameter set at once, the schema's
# defaults first, as a load from the URL would give them. A frame that fails shows its
# error; a value the lesson refuses (not the student's doing) throws.
SET_SNAPSHOT = """async (values) => {
    const schema = JSON.parse(document.getElementById("page-data").textContent).demo.params;
    try {
        await window.demo.set({ ...Object.fromEntries(schema.map((param) => [param.name, param.default])), ...values });
    } catch (error) {
        const box = document.getElementById("demo-error");
        if (box.hidden) throw error;
        return { log: box.innerText };
    }
    return { shot: window.demo.snapshot() };
}"""


@dataclass
class Render:
    image: np.ndarray | None  # H×W×4 uint8 RGBA, row 0 at the top (from demo.snapshot()), None on failure
    log: str | None  # the compile/link error text shown by the page (#demo-error), if any
    timed_out: bool


def route_request(url: str, method: str, origin: str, lesson: str, shader: str) -> str:
    """What a grader page may fetch: "source" (the student's shader, answered from memory),
    "allow" (the lesson's page and the site's static and vendor files) or "refuse"."""
    parts = urlsplit(url)
    if method != "GET" or f"{parts.scheme}://{parts.netloc}" != origin:
        return "refuse"
    if parts.path == f"/static/{shader}":
        return "source"
    if parts.path == f"/demos/{lesson}" or parts.path.startswith(ALLOWED_PREFIXES):
        return "allow"
    return "refuse"


def site_digest() -> bytes:
    """A hash of RENDER_INPUTS' contents (2 ms): what a cached response or reference image was made from."""
    digest = hashlib.sha256()
    for root in RENDER_INPUTS:
        for path in sorted(root.rglob("*")) if root.is_dir() else [root]:
            if path.is_file():
                digest.update(str(path.relative_to(ROOT)).encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.digest()


def config_query(config: dict, size: tuple[int, int]) -> str:
    """A configuration as the lesson's URL spells it (booleans as 1/0, like web/js/core/params.js)."""
    values = {name: int(value) if isinstance(value, bool) else value for name, value in config.items()}
    return urlencode({**values, "width": size[0], "height": size[1]})


def _process_tree(marker: str) -> list[int]:
    """The ids of the browser launched with `marker` on its command line and of every process under it."""
    parents: dict[int, int] = {}
    roots = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            command = (entry / "cmdline").read_bytes()
            stat = (entry / "stat").read_text()
        except OSError:  # it has just exited
            continue
        pid = int(entry.name)
        parents[pid] = int(stat.rsplit(")", 1)[1].split()[1])  # the name in parentheses may hold spaces
        if marker.encode() in command:
            roots.append(pid)
    tree = set(roots)
    grown = True
    while grown:
        children = {pid for pid, parent in parents.items() if parent in tree} - tree
        tree |= children
        grown = bool(children)
    return sorted(tree)


def _kill_tree(marker: str) -> None:
    for pid in _process_tree(marker):
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


class _Watchdog:
    """Kills the browser when a render outlives its time. Playwright's own timeouts do not
    hold when the GPU hangs (measured: wait_for_function then never returns), but a call
    whose browser dies returns at once with an error. The timer thread touches no
    Playwright object: it only sends signals to the browser's processes."""

    def __init__(self, seconds: float, marker: str):
        self.fired = threading.Event()
        self._timer = threading.Timer(seconds, self._fire, args=(marker,))

    def _fire(self, marker: str) -> None:
        self.fired.set()
        _kill_tree(marker)

    def __enter__(self) -> _Watchdog:
        self._timer.start()
        return self

    def __exit__(self, *exc_info: object) -> None:
        self._timer.cancel()
        self._timer.join()  # a kill under way finishes before anyone looks at `fired`


class Renderer:
    """One warm headless Chromium (Playwright sync API, tools.browser.launch) for one worker thread,
    with at most `max_pages` pages open; thread-confined (create it in the thread that uses it)."""

    def __init__(self, site_url: str, max_pages: int = 2, playwright: Playwright | None = None):
        """`playwright`: a running Playwright of this thread to launch the browser from (its
        sync API allows one per thread: the tests already hold one); by default, its own."""
        self.site_url = site_url.rstrip("/")
        parts = urlsplit(self.site_url)
        self.origin = f"{parts.scheme}://{parts.netloc}"
        self.max_pages = max_pages
        self.launches = 0  # how many browsers this renderer has started (a timeout starts another)
        self._own_playwright = playwright is None
        self._playwright = sync_playwright().start() if playwright is None else playwright
        self._pages: OrderedDict[tuple[str, str, str], Page] = OrderedDict()  # by lesson, shader, source hash
        # The site's answers by URL (the lesson pages and their files), for every page's load:
        # routed requests skip the browser's cache, and the round trips to the server doubled
        # a load (2.3 s against 1.1 s).
        self._responses: dict[str, tuple[int, dict[str, str], bytes]] = {}
        self._site_digest = b""
        self._launch()

    def _launch(self) -> None:
        self._marker = f"--realismo-grader={uuid.uuid4().hex}"  # finds this browser's processes to kill
        self._browser = launch(self._playwright, (self._marker,))
        # A small window: the canvas's drawing buffer has the configuration's size whatever
        # the window, and SwiftShader composites less of the page (a load 10 % faster than at 800×600).
        # Spanish, the site's first language, for the error box's text around a compiler log.
        self._context = self._browser.new_context(
            viewport={"width": 320, "height": 240}, device_scale_factor=1, locale="es-ES", service_workers="block"
        )
        # What no page route answers (a popup, a page opened some other way) is refused.
        self._context.route("**/*", lambda route: route.abort("blockedbyclient"))
        self._context.route_web_socket("**/*", lambda socket: socket.close())
        self._pages.clear()
        self.launches += 1

    @property
    def browser_version(self) -> str:
        return self._browser.version

    def render(self, exercise: Exercise, source: str, config: dict, timeout: float = RENDER_TIMEOUT) -> Render:
        watchdog = _Watchdog(timeout, self._marker)
        try:
            with watchdog:
                result = self._render(exercise, source, config, timeout)
        except PlaywrightError as error:  # Playwright's timeout, or a call cut short by the watchdog's kill
            if not (watchdog.fired.is_set() or isinstance(error, PlaywrightTimeout)):
                raise
            result = None
        if result is None or watchdog.fired.is_set():
            self._replace_browser()
            return Render(image=None, log=None, timed_out=True)
        if "log" in result:
            return Render(image=None, log=result["log"], timed_out=False)
        shot = result["shot"]
        rgba = np.frombuffer(base64.b64decode(shot["rgba"]), dtype=np.uint8)
        return Render(image=rgba.reshape(shot["height"], shot["width"], 4), log=None, timed_out=False)

    def _render(self, exercise: Exercise, source: str, config: dict, timeout: float) -> dict:
        """The page's answer: {"shot": demo.snapshot()} or {"log": the error box's text}."""
        key = (exercise.lesson, exercise.shader, hashlib.sha256(source.encode()).hexdigest())
        page = self._pages.pop(key, None)
        if page is not None:
            width, height = exercise.size
            values = {**config, "width": width, "height": height}
            result = page.wait_for_function(SET_SNAPSHOT, arg=values, timeout=timeout * 1000).json_value()
        else:
            while len(self._pages) >= self.max_pages:
                _, oldest = self._pages.popitem(last=False)
                oldest.close()
            page = self.open_page(exercise, source, config_query(config, exercise.size), timeout)
            result = page.wait_for_function(LOADED_SNAPSHOT, timeout=timeout * 1000).json_value()
        if "log" in result:
            page.close()  # a page that could not draw is of no use to the next configuration
        else:
            self._pages[key] = page  # the most recently used, last
        return result

    def open_page(self, exercise: Exercise, source: str, query: str, timeout: float = RENDER_TIMEOUT) -> Page:
        """A new page of the lesson with `source` in place of the exercise's shader, loading
        (render waits for its frame); every request it makes goes through route_request."""

        def handle(route: Route) -> None:
            request = route.request
            verdict = route_request(request.url, request.method, self.origin, exercise.lesson, exercise.shader)
            if verdict == "source":
                route.fulfill(status=200, content_type="text/plain; charset=utf-8", body=source)
            elif verdict == "allow":
                self._fulfil_from_cache(route)
            else:
                route.abort("blockedbyclient")

        digest = site_digest()
        if digest != self._site_digest:  # an edited lesson is never drawn from old files
            self._responses.clear()
            self._site_digest = digest
        page = self._context.new_page()
        page.route("**/*", handle)
        page.goto(f"{self.site_url}/demos/{exercise.lesson}?{query}", wait_until="commit", timeout=timeout * 1000)
        return page

    def _fulfil_from_cache(self, route: Route) -> None:
        url = route.request.url
        cached = self._responses.get(url)
        if cached is None:
            response = route.fetch()
            cached = (response.status, response.headers, response.body())
            if response.status == 200:
                self._responses[url] = cached
        status, headers, body = cached
        route.fulfill(status=status, headers=headers, body=body)

    def _replace_browser(self) -> None:
        self._kill_browser()
        self._launch()

    def _kill_browser(self) -> None:
        _kill_tree(self._marker)
        try:
            self._browser.close()  # Playwright's side of it: the process is gone already
        except PlaywrightError:
            pass

    def close(self) -> None:
        try:
            self._browser.close()
        finally:
            if self._own_playwright:
                self._playwright.stop()
