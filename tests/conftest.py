from __future__ import annotations

import pytest
from playwright.sync_api import sync_playwright

from tests.browser_page import DemoPage
from tools.browser import launch
from tools.live_server import live_server


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption(
        "--update-expected",
        action="store_true",
        help="rewrite tests/expected/*.png from this run (refused if the renderer differs from the recorded one)",
    )


@pytest.fixture(scope="session")
def server_url():
    with live_server() as url:
        yield url


@pytest.fixture(scope="session")
def browser():
    with sync_playwright() as playwright:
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


@pytest.fixture
def demo_page(browser_context, server_url):
    """A fresh page per test; the test fails if the page logged an error or left a GL error."""
    page = DemoPage(browser_context.new_page(), server_url)
    yield page
    try:
        page.assert_clean()
    finally:
        page.page.close()
