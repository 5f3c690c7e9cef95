"""Debian's Chromium driven by Playwright, with SwiftShader for WebGL 2.

Playwright cannot download its own browser here, so we always pass the path of
the system Chromium (CHROMIUM_PATH overrides `shutil.which("chromium")`).
"""

from __future__ import annotations

import os
import shutil

CHROMIUM_ARGS = [
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--no-sandbox",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
    "--disable-sync",
]


def chromium_path() -> str:
    path = os.environ.get("CHROMIUM_PATH") or shutil.which("chromium")
    if not path:
        raise RuntimeError("Chromium not found: install Debian's 'chromium' package or set CHROMIUM_PATH")
    return path


def launch(playwright, extra_args: tuple[str, ...] = ()):
    return playwright.chromium.launch(executable_path=chromium_path(), args=[*CHROMIUM_ARGS, *extra_args], headless=True)
