"""Benchmark: median milliseconds per frame of every built demo, at its defaults and
its major variants, next to one plain pass of the same scene (every object drawn
once, opaque, no effect), at 512×512 and 1024×1024 in headless Chromium.

    bash scripts/bench.sh [--frames N]

Writes bench/results.json and bench/results.md, and puts the table in README.md
(between its bench:start and bench:end markers). Each frame is timed in the page
(demo.timeFrames) with a 1×1 readPixels after it, so the GPU work is included.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import statistics
from pathlib import Path

from playwright.sync_api import sync_playwright

from server.catalog import DEMOS
from tools.browser import launch
from tools.live_server import live_server

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "bench"
README = ROOT / "README.md"
SIZES = (512, 1024)

# The variants worth timing per lesson (their defaults are always timed).
VARIANTS: dict[str, dict[str, dict[str, str]]] = {
    "transparency": {
        "faces=none": {"faces": "none"},
        "faces=cull-back": {"faces": "cull-back"},
        "view=compare-faces": {"view": "compare-faces"},
        "depthWrite=on": {"depthWrite": "on"},
        "buffer=depth": {"buffer": "depth"},
    },
}
# Budgets from the issues, as a ratio to one plain pass.
BUDGETS = {"transparency": 1.5}


def measure(page, base: str, slug: str, size: int, params: dict, frames: int, plain: bool = False) -> float:
    query = "&".join(f"{name}={value}" for name, value in {**params, "width": size, "height": size}.items())
    page.goto(f"{base}/demos/{slug}?{query}")
    page.wait_for_function("window.demo !== undefined && window.demo.ready !== null")
    times = page.evaluate(
        "([frames, plain]) => window.demo.ready.then((demo) => demo.timeFrames(frames, { plain }))", [frames, plain]
    )
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=30, help="frames timed per measurement (median reported)")
    args = parser.parse_args()
    rows = []
    with live_server() as base, sync_playwright() as playwright:
        browser = launch(playwright)
        page = browser.new_page()
        for demo in (demo for demo in DEMOS if demo.built):
            variants = {"defaults": {}, **VARIANTS.get(demo.slug, {})}
            for size in SIZES:
                plain = measure(page, base, demo.slug, size, {}, args.frames, plain=True)
                for name, params in variants.items():
                    ms = measure(page, base, demo.slug, size, params, args.frames)
                    rows.append({"demo": demo.slug, "variant": name, "size": size, "ms": round(ms, 2),
                                 "plain_ms": round(plain, 2), "ratio": round(ms / plain, 2)})
                    print(f"{demo.slug:14} {name:20} {size:5}  {ms:8.2f} ms  plain {plain:8.2f} ms  ×{ms / plain:.2f}")
        renderer = page.evaluate(
            "() => { const gl = window.demo.gl; const d = gl.getExtension('WEBGL_debug_renderer_info');"
            " return d ? gl.getParameter(d.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER); }"
        )
        machine = {"browser": browser.version, "renderer": renderer, "cores": os.cpu_count(), "platform": platform.platform()}
        browser.close()
    OUT.mkdir(exist_ok=True)
    (OUT / "results.json").write_text(json.dumps({"machine": machine, "frames": args.frames, "results": rows}, indent=2) + "\n")
    table = markdown(rows, machine, args.frames)
    (OUT / "results.md").write_text(table)
    readme = README.read_text()
    README.write_text(re.sub(r"(<!-- bench:start -->\n).*?(<!-- bench:end -->)", lambda m: m[1] + table + m[2], readme, flags=re.S))
    print(f"wrote {OUT / 'results.json'}, {OUT / 'results.md'} and the table in {README.name}")


def markdown(rows: list[dict], machine: dict, frames: int) -> str:
    lines = [
        f"Median of {frames} frames; Chromium {machine['browser']}, {machine['renderer']}, {machine['cores']} cores.",
        "",
        "| demo | variant | size | ms/frame | one plain pass (ms) | ratio | budget |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        budget = BUDGETS.get(row["demo"]) if row["variant"] == "defaults" else None
        verdict = f"≤ {budget}× {'✓' if row['ratio'] <= budget else '✗'}" if budget else ""
        lines.append(
            f"| {row['demo']} | {row['variant']} | {row['size']}² | {row['ms']:.2f} | {row['plain_ms']:.2f} "
            f"| {row['ratio']:.2f}× | {verdict} |"
        )
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
