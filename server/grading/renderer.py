"""A student's shader rendered by the lesson's own page, in a warm headless Chromium.

The grader keeps one page per lesson open (`/demos/<lesson>`, the same module the
students see, no second copy), loaded once with the lesson's own files. A submission
is swapped in, not loaded: its source goes into the page's shader-override map
(web/js/core/program.js), `demo.reload()` compiles the lesson again with it, and
`demo.load()` of the configuration and the grading size (every parameter: the schema's
defaults, then those) draws the frame that `demo.snapshot()` reads. The page's state is
reset by that swap: the override map holds this source only, every parameter and the
canvas size are set, and `reload()` disposes of the previous programs and meshes.
Every request the page makes goes through `route_request`, which lets through only
the lesson page itself, `/static/` and `/vendor/` of the site, and refuses the rest
(other origins, `/api/`, other pages, WebSockets): only GLSL comes from the student.

The time limit covers the student's shader only (the swap: its compile, link and
frames), never a page load or a browser start, and it is measured against the
solution on the same browser: max(TIME_LIMIT_FLOOR, TIME_LIMIT_FACTOR × the
solution's slowest configuration there), calibrated the first time the browser
grades an exercise.

A shader that loops forever hangs SwiftShader in the GPU process, which every page of
the browser shares: measured, closing the page returns at once but the next page's
load never finishes. So a render that outlives its limit replaces the whole browser:
its process tree is killed (SIGKILL, by the ids of the browser launched with this
renderer's marker) and a new one is launched.
"""

from __future__ import annotations

import base64
import hashlib
import os
import signal
import threading
import time
import uuid
from dataclasses import dataclass
from pathlib import Path
from stat import S_ISREG
from urllib.parse import urlencode, urlsplit

import numpy as np
from playwright.sync_api import Error as PlaywrightError
from playwright.sync_api import Page, Playwright, Route, sync_playwright

from server.exercises.exercise import Exercise
from server.grading.browser import launch
from server.grading.caches import locked_cache
from server.site.paths import ROOT, SERVER_DIR, TEMPLATES_DIR, WEB_DIR

# The student's time (see the module's docstring): a floor for solutions that draw in a
# tenth of a second, and a factor for those that take longer.
TIME_LIMIT_FLOOR = 3.0
TIME_LIMIT_FACTOR = 10.0
# What is not the student's time: a page's load, and the solution's own renders (the
# calibration and the references). Generous: only a broken grader reaches them.
PAGE_TIMEOUT = 60.0
SOLUTION_TIMEOUT = 60.0
DIGEST_INTERVAL = 1.0  # seconds: how soon an edited lesson file reaches the warm pages
# The GPU process keeps what it compiled of every shader it was given (SwiftShader's and
# ANGLE's caches): measured, 111 MiB after 10 submissions, 163 MiB after 300, while the
# pages themselves stay the size of one load. So a browser is replaced between two
# submissions once it has built this many sources: 2 s of relaunch and calibration in 200
# gradings, and a grader's memory within 20 % of its first figure.
SOURCES_PER_BROWSER = 200
ALLOWED_PREFIXES = ("/static/", "/vendor/")
# Everything a lesson's image depends on besides the exercise: the lesson code, its
# shaders and scenes, the parameters' defaults and the page.
RENDER_INPUTS = (WEB_DIR / "js", WEB_DIR / "shaders", WEB_DIR / "scenes", SERVER_DIR / "lessons" / "catalog.py",
                 TEMPLATES_DIR)

# The page loaded with the lesson's own files: its first complete frame drawn.
LOADED = """() => {
    const box = document.getElementById("demo-error");
    if (box && !box.hidden) throw new Error(`the lesson does not draw: ${box.innerText}`);
    const ready = window.demo?.ready;
    return ready && ready.then(() => true);
}"""

# A submission swapped into a loaded page (the demo contract's useShader: the lesson is
# initialised again with it, unless the page already draws exactly it), and every parameter
# set at once, as a load from the URL would give them. A shader that does not compile or
# link, or a frame that fails, shows its error (`log`); a value the lesson refuses (not the
# student's doing) leaves none, and raises.
SWAP_SNAPSHOT = ("(swap) => demo.useShader(swap).then(() => demo.load(swap.values)).then("
                 "() => ({ shot: demo.snapshot() }), (error) => ({ log: demo.shownError, error: String(error) }))")


@dataclass
class Render:
    image: np.ndarray | None  # H×W×4 uint8 RGBA, row 0 at the top (from demo.snapshot()), None on failure
    log: str | None  # the compile/link error text shown by the page (#demo-error), if any
    timed_out: bool
    seconds: float  # the swap's wall time: the shader's compile, link and frames


def route_request(url: str, method: str, origin: str, lesson: str) -> str:
    """What a grader page may fetch: "allow" (the lesson's page and the site's static and
    vendor files) or "refuse". The student's source never travels as a request: it is
    handed to the page through the demo contract's useShader."""
    parts = urlsplit(url)
    if method != "GET" or f"{parts.scheme}://{parts.netloc}" != origin:
        return "refuse"
    if parts.path == f"/demos/{lesson}" or parts.path.startswith(ALLOWED_PREFIXES):
        return "allow"
    return "refuse"


def site_digest() -> bytes:
    """A hash of RENDER_INPUTS' contents: what a cached response or reference image was made from.
    Hashed again only when a file's size or time changes (a stat of each: 0.3 ms, against 4 ms)."""
    files = []
    for root in RENDER_INPUTS:
        for path in sorted(root.rglob("*")) if root.is_dir() else [root]:
            info = path.stat()
            if S_ISREG(info.st_mode):
                files.append((path, info.st_mtime_ns, info.st_size))
    return _contents_digest(tuple(files))


@locked_cache(maxsize=4)
def _contents_digest(files: tuple[tuple[Path, int, int], ...]) -> bytes:
    digest = hashlib.sha256()
    for path, _, _ in files:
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
    """One warm headless Chromium (Playwright sync API, server.grading.browser.launch) for one worker
    thread, with one page per lesson; thread-confined (create it in the thread that uses it)."""

    def __init__(self, site_url: str, playwright: Playwright | None = None):
        """`playwright`: a running Playwright of this thread to launch the browser from (its
        sync API allows one per thread: the tests already hold one); by default, its own."""
        self.site_url = site_url.rstrip("/")
        parts = urlsplit(self.site_url)
        self.origin = f"{parts.scheme}://{parts.netloc}"
        self.launches = 0  # how many browsers this renderer has started (a timeout starts another)
        self._own_playwright = playwright is None
        self._playwright = sync_playwright().start() if playwright is None else playwright
        # By lesson and role: the students' page, and the solution's and the starter's, which
        # keep theirs compiled: a hidden configuration's images are then one frame each, not compiles.
        self._pages: dict[tuple[str, str], Page] = {}
        self._front: Page | None = None  # the page last brought to the front
        # The solution's slowest configuration on this browser, in seconds, by exercise id.
        self._solution_seconds: dict[str, float] = {}
        # The site's answers by URL (the lesson pages and their files), for every page's load:
        # routed requests skip the browser's cache, and the round trips to the server doubled
        # a load (2.3 s against 1.1 s).
        self._responses: dict[str, tuple[int, dict[str, str], bytes]] = {}
        self._site_digest = b""
        self._digest_checked = -DIGEST_INTERVAL
        self._launch()

    def _launch(self) -> None:
        self._marker = f"--realismo-grader={uuid.uuid4().hex}"  # finds this browser's processes to kill
        self._browser = launch(self._playwright, (self._marker,), unprivileged=True)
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
        self._solution_seconds.clear()  # another browser: calibrated again
        self.launches += 1
        self._sources = 0  # sources swapped into this browser's pages
        self._running: dict[tuple[str, str], tuple[str, str]] = {}  # by page: the exercise and source it runs

    @property
    def browser_version(self) -> str:
        return self._browser.version

    def time_limit(self, exercise: Exercise, floor: float = TIME_LIMIT_FLOOR) -> float:
        """The student's time for one configuration's swap on this browser."""
        seconds = self._solution_seconds.get(exercise.id)
        if seconds is None:
            seconds = self.calibrate(exercise)
        return max(floor, TIME_LIMIT_FACTOR * seconds)

    def calibrate(self, exercise: Exercise) -> float:
        """Renders the solution in every configuration now and keeps its slowest swap: what the
        time limit is measured against, and the canary that tells a slow machine from a slow shader.
        It is timed as a student's source is: new to the page (a comment makes it so), on a
        browser past its first compile (a new browser's first swap costs ten times more)."""
        solution = exercise.solution_source()
        self._solution_render(exercise, f"{solution}\n// warm-up\n", exercise.configs[0], 0)
        timed = f"{solution}\n// calibration {uuid.uuid4().hex}\n"
        slowest = max(self._solution_render(exercise, timed, config, index).seconds
                      for index, config in enumerate(exercise.configs))
        self._solution_seconds[exercise.id] = slowest
        return slowest

    def _solution_render(self, exercise: Exercise, source: str, config: dict, index: int) -> Render:
        render = self.render(exercise, source, config, SOLUTION_TIMEOUT)
        if render.image is None:
            problem = "timed out" if render.timed_out else render.log
            raise RuntimeError(f"the solution of {exercise.id} does not render in configuration {index + 1}: {problem}")
        return render

    def render(self, exercise: Exercise, source: str, config: dict, limit: float,
               size: tuple[int, int] | None = None, role: str = "student") -> Render:
        """`source` in place of the exercise's shader, drawn in `config` at `size` (by default
        the exercise's), on the lesson's page for `role` ("student"; "solution" or "starter" for the
        references). The page is loaded first if need be (not counted); the swap has `limit` seconds."""
        page = self.page(exercise, role)
        if self._running.get((exercise.lesson, role)) != (exercise.id, source):
            self._sources += 1
            self._running[(exercise.lesson, role)] = (exercise.id, source)
        width, height = size or exercise.size
        arguments = {"url": f"/static/{exercise.shader}", "source": source, "uniforms": exercise.uniforms(),
                     "values": {**config, "width": width, "height": height}}
        watchdog = _Watchdog(limit, self._marker)
        start = time.perf_counter()
        try:
            with watchdog:
                result = page.evaluate(SWAP_SNAPSHOT, arguments)
        except PlaywrightError:  # a call cut short by the watchdog's kill; anything else is the grader's
            if not watchdog.fired.is_set():
                raise
        seconds = time.perf_counter() - start
        if watchdog.fired.is_set():
            self._replace_browser()
            return Render(image=None, log=None, timed_out=True, seconds=seconds)
        if "log" in result:
            if result["log"] is None:
                raise RuntimeError(f"the lesson {exercise.lesson} refuses a configuration: {result['error']}")
            return Render(image=None, log=result["log"], timed_out=False, seconds=seconds)
        shot = result["shot"]
        rgba = np.frombuffer(base64.b64decode(shot["rgba"]), dtype=np.uint8)
        return Render(image=rgba.reshape(shot["height"], shot["width"], 4), log=None, timed_out=False, seconds=seconds)

    def refresh(self) -> None:
        """Between two submissions (the grading queue calls it): a browser that has built
        SOURCES_PER_BROWSER sources is replaced, before it grows any further."""
        if self._sources >= SOURCES_PER_BROWSER:
            self._replace_browser()

    def page(self, exercise: Exercise, role: str = "student") -> Page:
        """The lesson's warm page, loaded with the lesson's own files the first time."""
        if time.monotonic() - self._digest_checked > DIGEST_INTERVAL:
            self._check_site()
        page = self._pages.get((exercise.lesson, role))
        if page is None or page.is_closed():
            page = self.open_page(exercise.lesson, config_query({}, exercise.size))
            page.wait_for_function(LOADED, timeout=PAGE_TIMEOUT * 1000)
            self._pages[(exercise.lesson, role)] = page
        if page is not self._front:  # a page behind another gets its animation frames late (2.7 s against 0.4 s)
            page.bring_to_front()
            self._front = page
        return page

    def _check_site(self) -> None:
        digest = site_digest()
        self._digest_checked = time.monotonic()
        if digest != self._site_digest:  # an edited lesson is never drawn from old files
            self._responses.clear()
            for page in self._pages.values():
                page.close()
            self._pages.clear()
            self._solution_seconds.clear()
            self._site_digest = digest

    def open_page(self, lesson: str, query: str) -> Page:
        """A new page of the lesson, loading (with its own shaders); every request it makes
        goes through route_request, and the site's files are answered from memory."""

        def handle(route: Route) -> None:
            request = route.request
            if route_request(request.url, request.method, self.origin, lesson) == "allow":
                self._fulfil_from_cache(route)
            else:
                route.abort("blockedbyclient")

        page = self._context.new_page()
        page.route("**/*", handle)
        page.goto(f"{self.site_url}/demos/{lesson}?{query}", wait_until="commit", timeout=PAGE_TIMEOUT * 1000)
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
