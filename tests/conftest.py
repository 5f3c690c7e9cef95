from __future__ import annotations

import os

import pytest
from playwright.sync_api import sync_playwright

from server.grading.browser import launch
from server.grading.renderer import Renderer
from server.local_site import live_server
from tests.browser_page import DemoPage

FAILED = pytest.StashKey[bool]()
# FastAPI's TestClient asks for the host «testserver»: allowed beside the loopback's
# (server/site/settings.py), in the tests' own processes and in the servers they start.
os.environ.setdefault("REALISMO_ALLOWED_HOSTS", "testserver,localhost,127.0.0.1")


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption(
        "--update-expected",
        action="store_true",
        help="rewrite tests/expected/*.png from this run (refused if the renderer differs from the recorded one)",
    )


# The kinds of test a developer may leave out (`-m "not slow"`, what `scripts/test.sh --fast`
# runs): each test is marked by the fixtures it uses, and `slow` by hand, at its module or test.
MARKERS = {
    "browser": "draws in headless Chromium (a lesson's page, or the grader's renderer)",
    "grader": "grades answers through the real grader (its renderer and FLIP)",
    "postgres": "runs against a PostgreSQL of its own (tests/postgres.py)",
    "slow": "takes minutes: every known answer or mutant of every exercise graded; left out by --fast",
    "dirty_page": "the test changes the page itself (request routes, init scripts): replace it after",
}
BROWSER_FIXTURES = {"playwright", "browser", "browser_context", "worker_page", "demo_page", "renderer"}
GRADER_FIXTURES = {"renderer"}


def pytest_configure(config: pytest.Config) -> None:
    for name, meaning in MARKERS.items():
        config.addinivalue_line("markers", f"{name}: {meaning}")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        used = set(getattr(item, "fixturenames", ()))
        if used & BROWSER_FIXTURES:
            item.add_marker("browser")
        if used & GRADER_FIXTURES:
            item.add_marker("grader")
        callspec = getattr(item, "callspec", None)
        if "postgres_url" in used or (callspec is not None and "postgresql" in callspec.params.values()):
            item.add_marker("postgres")


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item: pytest.Item):
    report = yield
    if report.failed:
        item.stash[FAILED] = True
    return report


@pytest.fixture(scope="session")
def server_url():
    with live_server() as url:
        yield url


@pytest.fixture(scope="session")
def playwright():
    """The worker's one Playwright: its sync API allows one per thread (graders share it)."""
    with sync_playwright() as running:
        yield running


@pytest.fixture(scope="module")
def renderer(server_url, playwright):
    """The grader's own renderer (its page per exercise, warm), one per test module."""
    renderer = Renderer(server_url, playwright=playwright)
    yield renderer
    renderer.close()


@pytest.fixture(scope="session")
def browser(playwright):
    chromium = launch(playwright)
    yield chromium
    chromium.close()


@pytest.fixture(scope="session")
def browser_context(browser):
    """One context per worker: a new one per test costs a fifth of a second, and no
    test relies on storage that another could leave behind (those that need other
    settings, touch or a device pixel ratio, make their own)."""
    context = browser.new_context(viewport={"width": 1000, "height": 800}, device_scale_factor=1, locale="es-ES")
    yield context
    context.close()


@pytest.fixture(scope="session")
def worker_page(browser_context, server_url):
    """The worker's page: consecutive tests of a lesson share its load (DemoPage.open)."""
    page = DemoPage(browser_context, server_url)
    yield page
    page.page.close()


@pytest.fixture
def demo_page(worker_page, request):
    """The worker's page; the test fails if the page logged an error or left a GL error.
    The problems are checked and cleared after each test, so one arriving between two
    tests is charged to the next rather than lost. After a failure, or a test marked
    dirty_page, a new page replaces it: nothing such a test left behind reaches another."""
    yield worker_page
    try:
        worker_page.assert_clean()
    except Exception:
        worker_page.renew()
        raise
    worker_page.problems.clear()
    if request.node.get_closest_marker("dirty_page") or request.node.stash.get(FAILED, False):
        worker_page.renew()
