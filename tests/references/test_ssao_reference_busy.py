"""The SSAO page when the server refuses a reference for now (503 with Retry-After):
it says so, waits and asks again, and the reference arrives; it is no failure."""

from __future__ import annotations

import time
from urllib.parse import urlparse

import pytest

SLUG = "ssao"


@pytest.mark.dirty_page
def test_a_busy_server_is_shown_then_asked_again(demo_page):
    page = demo_page.page
    busy = {"refusals": 0, "on": True}

    def answer(route) -> None:
        if busy["on"]:
            busy["refusals"] += 1
            route.fulfill(status=503, headers={"Retry-After": "1"}, json={"detail": "ocupado / busy"})
        else:
            route.continue_()

    page.route(lambda url: urlparse(url).path == "/api/ssao/reference", answer)
    demo_page.open(SLUG, {"view": "ground-truth"}, width=96, height=72, fresh=True)
    page.wait_for_function("() => window.demo.info().reference?.status === 'busy'", timeout=30_000)
    reference = demo_page.info()["reference"]
    assert reference["retryAfter"] == 1 and reference["detail"] == ""
    status = page.locator("#demo-status")
    assert "ocupado" in status.inner_text() and "1 s" in status.inner_text()

    deadline = time.monotonic() + 30
    while busy["refusals"] < 2:  # it asked again after Retry-After
        assert time.monotonic() < deadline, "the page did not ask again"
        page.wait_for_timeout(100)  # the route handler runs while Playwright waits
    assert demo_page.info()["reference"]["status"] == "busy"
    busy["on"] = False
    page.wait_for_function("() => window.demo.info().reference.status === 'done'", timeout=120_000)
    # Chromium logs every 4xx/5xx a page fetches; these were the test's own.
    demo_page.problems[:] = [problem for problem in demo_page.problems if "status of 503" not in problem]
