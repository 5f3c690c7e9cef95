"""Expected images: PNGs in tests/expected/, recorded on one renderer.

A comparison allows a per-channel tolerance and, in any 16×16 window, only a few
pixels beyond it: a small, concentrated error (a missing corner of a cube) fails
even when it is a tiny share of the image. A failure writes actual, expected and
diff PNGs to tests/failures/<name>/.

`pytest --update-expected` rewrites the PNGs from the current run, but refuses
when the renderer is not the one recorded in tests/expected/renderer.json
(delete that file on purpose to re-record on another renderer).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from server.site.png import read_png, write_png

EXPECTED_DIR = Path(__file__).with_name("expected")
FAILURES_DIR = Path(__file__).with_name("failures")
RENDERER_FILE = EXPECTED_DIR / "renderer.json"

CHANNEL_TOLERANCE = 3  # in 1/255
WINDOW = 16
WINDOW_CAP = 4  # differing pixels allowed in any WINDOW×WINDOW window


@dataclass
class Comparison:
    matches: bool
    differing: int
    worst_window: int
    max_error: int
    diff: np.ndarray  # H×W×4 picture of the differences

    def __str__(self) -> str:
        return (
            f"{self.differing} pixels beyond ±{CHANNEL_TOLERANCE}/255, up to {self.worst_window} in one "
            f"{WINDOW}×{WINDOW} window (cap {WINDOW_CAP}), max error {self.max_error}"
        )


def compare(actual: np.ndarray, expected: np.ndarray) -> Comparison:
    if actual.shape != expected.shape:
        blank = np.zeros((*actual.shape[:2], 4), np.uint8)
        return Comparison(False, actual.shape[0] * actual.shape[1], WINDOW * WINDOW, 255, blank)
    error = np.abs(actual.astype(np.int32) - expected.astype(np.int32)).max(axis=2)
    bad = (error > CHANNEL_TOLERANCE).astype(np.int32)
    # Differing pixels in every window, from a summed-area table.
    table = np.pad(bad.cumsum(0).cumsum(1), ((1, 0), (1, 0)))
    height, width = bad.shape
    size_y, size_x = min(WINDOW, height), min(WINDOW, width)
    windows = (
        table[size_y:, size_x:] - table[:-size_y, size_x:] - table[size_y:, :-size_x] + table[:-size_y, :-size_x]
    )
    worst = int(windows.max())
    diff = np.zeros((height, width, 4), np.uint8)
    diff[..., 3] = 255
    diff[..., :3] = (expected[..., :3] // 4)[..., :3]
    diff[bad.astype(bool)] = [255, 0, 255, 255]
    return Comparison(worst <= WINDOW_CAP, int(bad.sum()), worst, int(error.max()), diff)


def recorded_renderer() -> str | None:
    if not RENDERER_FILE.exists():
        return None
    return json.loads(RENDERER_FILE.read_text())["renderer"]


def check_expected(config: pytest.Config, name: str, actual: np.ndarray, renderer: str) -> None:
    """Asserts that `actual` matches tests/expected/<name>.png (or records it with --update-expected)."""
    path = EXPECTED_DIR / f"{name}.png"
    if config.getoption("--update-expected"):
        recorded = recorded_renderer()
        if recorded is not None and recorded != renderer:
            pytest.fail(
                f"refusing to rewrite expected images: they were recorded on «{recorded}» and this run "
                f"renders with «{renderer}». Delete {RENDERER_FILE} to re-record on purpose."
            )
        write_png(path, actual)
        RENDERER_FILE.write_text(json.dumps({"renderer": renderer}, indent=2) + "\n")
        return
    assert path.exists(), f"{path} is missing: run the tests with --update-expected to record it"
    expected = read_png(path)
    result = compare(actual, expected)
    if not result.matches:
        folder = FAILURES_DIR / name
        write_png(folder / "actual.png", actual)
        write_png(folder / "expected.png", expected)
        write_png(folder / "diff.png", result.diff)
        pytest.fail(f"{name}: {result} (see {folder})")


def assert_each_mistake_rejected(demo_page, slug: str, golden: str, mistakes: dict[str, dict], **size) -> None:
    """The lesson at its defaults (at the golden's `size`, width=… height=…, if not the
    default one) matches tests/expected/<golden>.png, and every mistake (name →
    parameters, each set alone from the defaults) is rejected by that image."""
    expected = read_png(EXPECTED_DIR / f"{golden}.png")
    demo_page.open(slug, **size)
    assert compare(demo_page.snapshot(), expected).matches, "the correct image must match first"
    for name, mistake in mistakes.items():
        demo_page.reset()
        demo_page.set(**mistake)
        result = compare(demo_page.snapshot(), expected)
        assert not result.matches, f"{name} was not rejected: {result}"
