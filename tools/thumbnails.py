"""Renders the index thumbnails of the built lessons from their own demos.

    .venv/bin/python -m tools.thumbnails

Each thumbnail is the lesson's snapshot() at its defaults, 320×200, written to
web/img/thumbs/<slug>.png. Lessons still to come keep a drawn SVG.
"""

from __future__ import annotations

import base64
from pathlib import Path

import numpy as np
from playwright.sync_api import sync_playwright

from server.catalog import DEMOS
from server.png import write_png
from tools.browser import launch
from tools.live_server import live_server

THUMBS = Path(__file__).resolve().parent.parent / "web" / "img" / "thumbs"


def main() -> None:
    with live_server() as base, sync_playwright() as playwright:
        browser = launch(playwright)
        page = browser.new_page()
        for demo in DEMOS:
            if not demo.built:
                continue
            page.goto(f"{base}/demos/{demo.slug}?width=320&height=200")
            page.wait_for_function("window.demo !== undefined && window.demo.ready !== null")
            shot = page.evaluate("window.demo.ready.then((demo) => demo.snapshot())")
            pixels = np.frombuffer(base64.b64decode(shot["rgba"]), np.uint8).reshape(shot["height"], shot["width"], 4)
            write_png(THUMBS / f"{demo.slug}.png", pixels)
            print(f"wrote {THUMBS / demo.slug}.png")
        browser.close()


if __name__ == "__main__":
    main()
