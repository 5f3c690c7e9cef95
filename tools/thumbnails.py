"""Renders the index thumbnails of the built lessons from their own demos.

    .venv/bin/python -m tools.thumbnails [--lessons SLUG …]

Each thumbnail is the lesson's snapshot() at its defaults, 320×200, written to
web/img/thumbs/<slug>.png. Lessons still to come keep a drawn SVG.
"""

from __future__ import annotations

import argparse
import base64
from pathlib import Path

import numpy as np
from playwright.sync_api import sync_playwright

from server.grading.browser import launch
from server.lessons.catalog import DEMOS, DEMOS_BY_SLUG
from server.local_site import live_server
from server.site.png import write_png

THUMBS = Path(__file__).resolve().parent.parent / "web" / "img" / "thumbs"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lessons", nargs="+", choices=list(DEMOS_BY_SLUG), metavar="SLUG",
                        help="render only these lessons' thumbnails (default: all)")
    args = parser.parse_args()
    lessons = [DEMOS_BY_SLUG[slug] for slug in args.lessons] if args.lessons else [d for d in DEMOS if d.built]
    with live_server() as base, sync_playwright() as playwright:
        browser = launch(playwright)
        page = browser.new_page()
        for demo in lessons:
            page.goto(f"{base}/demos/{demo.slug}?width=320&height=200")
            page.wait_for_function("() => window.demo !== undefined && window.demo.ready !== null")
            shot = page.evaluate("window.demo.ready.then((demo) => demo.snapshot())")
            pixels = np.frombuffer(base64.b64decode(shot["rgba"]), np.uint8).reshape(shot["height"], shot["width"], 4)
            write_png(THUMBS / f"{demo.slug}.png", pixels)
            print(f"wrote {THUMBS / demo.slug}.png")
        browser.close()


if __name__ == "__main__":
    main()
