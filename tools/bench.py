"""Benchmark: median milliseconds per frame of every built demo, at its defaults and
its major variants, next to one plain pass of the same scene (every object drawn
once, opaque, no effect), at 512×512 and 1024×1024 in headless Chromium; how the
cost of a lesson grows with one parameter (shadow mapping: the map's size and the
PCF kernel; mirrors: the texture's size; SSAO: the samples), at 512×512, and with
the canvas's size (SSAO); and the time of the SSAO lesson's ray-traced reference.

    bash scripts/bench.sh [--frames N]

Writes bench/results.json, bench/results.md and one plot per sweep
(bench/<demo>-<parameter>.png), and puts the tables in README.md (between its
bench:start and bench:end markers). Each frame is timed in the page
(demo.timeFrames) with a 1×1 readPixels after it, so the GPU work is included.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import statistics
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # no screen: draw straight to PNG
import matplotlib.pyplot as plt  # noqa: E402
from playwright.sync_api import sync_playwright  # noqa: E402

from server.catalog import DEMOS  # noqa: E402
from tools.browser import launch  # noqa: E402
from tools.live_server import live_server  # noqa: E402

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
    "projective-shadows": {
        "stencil=off": {"stencil": "off"},
        "doubleBlend=on": {"doubleBlend": "on"},
        "shadowAlpha=1": {"shadowAlpha": "1"},
        "buffer=stencil": {"buffer": "stencil"},
    },
    "shadow-mapping": {
        "pcf=1": {"pcf": "1"},
        "pcf=7": {"pcf": "7"},
        "filter=linear": {"filter": "linear"},
        "light=directional": {"light": "directional"},
        "mapSize=4096": {"mapSize": "4096"},
        "view=shadow-map": {"view": "shadow-map"},
        "inset=off": {"inset": "off"},
    },
    "mirrors": {
        "method=texture": {"method": "texture"},
        "method=stencil": {"method": "stencil"},
        "mirror=floor": {"mirror": "floor"},
        "mirror=wall": {"mirror": "wall"},
        "compare=1": {"compare": "1"},
        "stencil=off": {"stencil": "off"},
        "buffer=stencil": {"buffer": "stencil"},
        "view=mirror-texture": {"view": "mirror-texture"},
    },
    "ssao": {
        "blur=box": {"blur": "box"},
        "blur=off": {"blur": "off"},
        "noise=off": {"noise": "off"},
        "samples=64": {"samples": "64"},
        "compare=1": {"compare": "1"},
        "view=ao-blurred": {"view": "ao-blurred"},
    },
}
# Budgets from the issues, as a ratio to one plain pass, for the defaults.
BUDGETS = {"transparency": 1.5, "projective-shadows": 2.0, "shadow-mapping": 2.5, "mirrors": 2.3, "ssao": 4.0}
# How the cost grows with one parameter, the others at their defaults.
SWEEPS: dict[str, dict[str, list[str]]] = {
    "shadow-mapping": {
        "mapSize": ["256", "512", "1024", "2048", "4096"],
        "pcf": ["1", "3", "5", "7"],
    },
    "mirrors": {"textureSize": ["64", "128", "256", "512", "1024", "2048"]},
    "ssao": {"samples": ["4", "8", "16", "32", "64"]},
}
# How the cost grows with the canvas (square, in pixels a side), at the defaults.
SIZE_SWEEPS: dict[str, list[int]] = {"ssao": [256, 384, 512, 768, 1024]}
# Parameters a sweep runs with besides the swept one (mirrors: textureSize only
# matters to the texture method, and the default method is the stencil one).
SWEEP_PARAMS: dict[str, dict[str, str]] = {"mirrors": {"method": "texture"}}
SWEEP_SIZE = 512


ROUNDS = 6  # the frames of a measurement alternate between the demo and its plain pass


def measure(page, base: str, slug: str, size: int, params: dict, frames: int) -> tuple[float, float]:
    """Median ms per frame of the demo with `params` and of one plain pass of the same
    scene, timed in alternating rounds on one page so that drift in the machine's
    speed touches both alike."""
    query = "&".join(f"{name}={value}" for name, value in {**params, "width": size, "height": size}.items())
    page.goto(f"{base}/demos/{slug}?{query}")
    page.wait_for_function("window.demo !== undefined && window.demo.ready !== null")
    times = page.evaluate(
        """([rounds, perRound]) => window.demo.ready.then((demo) => {
            const demoTimes = [], plainTimes = [];
            for (let round = 0; round < rounds; round++) {
                demoTimes.push(...demo.timeFrames(perRound));
                plainTimes.push(...demo.timeFrames(perRound, { plain: true }));
            }
            return [demoTimes, plainTimes];
        })""",
        [ROUNDS, max(1, frames // ROUNDS)],
    )
    return statistics.median(times[0]), statistics.median(times[1])


def timed(page, base: str, slug: str, size: int, params: dict, frames: int, **row) -> dict:
    """One measurement as a result row, next to the plain pass it is compared with."""
    ms, plain_ms = measure(page, base, slug, size, params, frames)
    label = " ".join(str(value) for value in row.values())
    print(f"{slug:18} {label:24} {size:5}  {ms:8.2f} ms  plain {plain_ms:8.2f} ms  ×{ms / plain_ms:.2f}")
    return {"demo": slug, **row, "size": size, "ms": round(ms, 2), "plain_ms": round(plain_ms, 2),
            "ratio": round(ms / plain_ms, 2)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=30, help="frames timed per measurement (median reported)")
    args = parser.parse_args()
    rows, sweeps = [], []
    built = [demo.slug for demo in DEMOS if demo.built]
    with live_server() as base, sync_playwright() as playwright:
        browser = launch(playwright)
        page = browser.new_page()
        for slug in built:
            variants = {"defaults": {}, **VARIANTS.get(slug, {})}
            for size in SIZES:
                for name, params in variants.items():
                    rows.append(timed(page, base, slug, size, params, args.frames, variant=name))
        for slug in (slug for slug in SWEEPS if slug in built):
            for name, values in SWEEPS[slug].items():
                for value in values:
                    sweeps.append(timed(page, base, slug, SWEEP_SIZE, {**SWEEP_PARAMS.get(slug, {}), name: value}, args.frames,
                                        parameter=name, value=value))
        for slug in (slug for slug in SIZE_SWEEPS if slug in built):
            for size in SIZE_SWEEPS[slug]:
                sweeps.append(timed(page, base, slug, size, {}, args.frames, parameter="size", value=str(size)))
        renderer = page.evaluate(
            "() => { const gl = window.demo.gl; const d = gl.getExtension('WEBGL_debug_renderer_info');"
            " return d ? gl.getParameter(d.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER); }"
        )
        machine = {"browser": browser.version, "renderer": renderer, "cores": os.cpu_count(), "platform": platform.platform()}
        browser.close()
    reference = time_reference()
    OUT.mkdir(exist_ok=True)
    (OUT / "results.json").write_text(
        json.dumps({"machine": machine, "frames": args.frames, "results": rows, "sweeps": sweeps,
                    "ssao_reference": reference}, indent=2) + "\n"
    )
    plots = plot(sweeps)
    tables = markdown(rows, machine, args.frames), reference_markdown(reference)
    table = tables[0] + sweep_markdown(sweeps, plots, folder="bench/") + tables[1]
    (OUT / "results.md").write_text(tables[0] + sweep_markdown(sweeps, plots, folder="") + tables[1])
    readme = README.read_text()
    README.write_text(re.sub(r"(<!-- bench:start -->\n).*?(<!-- bench:end -->)", lambda m: m[1] + table + m[2], readme, flags=re.S))
    print(f"wrote {OUT / 'results.json'}, {OUT / 'results.md'} and the table in {README.name}")


def time_reference() -> dict:
    """The SSAO lesson's ray-traced reference for its default view, computed here in
    one process (numpy's element-wise work runs on one core): wall and CPU seconds."""
    from server import ambient_occlusion as ao

    camera = ao.orbit_camera(**ao.DEFAULT_CAMERA, aspect=ao.DEFAULT_SIZE[0] / ao.DEFAULT_SIZE[1])
    start, cpu = time.perf_counter(), time.process_time()
    ao.reference_image(ao.load_scene(), *camera, *ao.DEFAULT_SIZE, ao.DEFAULT_RADIUS)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    print(f"ssao reference {ao.DEFAULT_SIZE[0]}×{ao.DEFAULT_SIZE[1]}: {wall:.2f} s wall, {cpu:.2f} s CPU")
    return {"size": list(ao.DEFAULT_SIZE), "rays": ao.RAYS, "radius": ao.DEFAULT_RADIUS,
            "seconds": round(wall, 2), "cpu_seconds": round(cpu, 2)}


def reference_markdown(reference: dict) -> str:
    width, height = reference["size"]
    return (f"\nThe SSAO lesson's ray-traced reference for its default view ({width}×{height} pixels, "
            f"{reference['rays']} rays each, radius {reference['radius']}): {reference['seconds']:.2f} s "
            f"({reference['cpu_seconds']:.2f} s of CPU), budget 30 s on one core.\n")


def markdown(rows: list[dict], machine: dict, frames: int) -> str:
    lines = [
        f"Median of {frames} frames of the demo and {frames} of its plain pass, alternating in {ROUNDS} rounds on one page; Chromium {machine['browser']}, {machine['renderer']}, {machine['cores']} cores.",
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


def plot(sweeps: list[dict]) -> list[str]:
    """One PNG per swept parameter: ms per frame against its value, with the plain pass."""
    written = []
    for demo, parameter in dict.fromkeys((row["demo"], row["parameter"]) for row in sweeps):
        points = [row for row in sweeps if (row["demo"], row["parameter"]) == (demo, parameter)]
        figure, axes = plt.subplots(figsize=(5.5, 3.4), dpi=110)
        labels = [row["value"] for row in points]
        axes.plot(labels, [row["ms"] for row in points], marker="o", label=f"{demo}, {parameter}")
        plain_ms = statistics.median(row["plain_ms"] for row in points)
        axes.axhline(plain_ms, color="grey", linestyle="--", label="one plain pass")
        budget = BUDGETS.get(demo)
        if budget:
            axes.axhline(budget * plain_ms, color="#c0392b", linestyle=":", label=f"budget ({budget}×)")
        axes.set_xlabel(parameter)
        axes.set_ylabel("ms per frame" if parameter == "size" else f"ms per frame ({points[0]['size']}²)")
        axes.set_ylim(bottom=0)
        axes.grid(alpha=0.3)
        axes.legend(fontsize=8)
        figure.tight_layout()
        name = f"{demo}-{parameter}.png"
        figure.savefig(OUT / name)
        plt.close(figure)
        written.append(name)
    return written


def sweep_markdown(sweeps: list[dict], plots: list[str], folder: str) -> str:
    """The sweep table and its plots, linked relative to the file they go in (`folder`)."""
    if not sweeps:
        return ""
    lines = ["", "How the cost grows with one parameter (the others at their defaults):", "",
             "| demo | parameter | value | size | ms/frame | one plain pass (ms) | ratio |", "|---|---|---|---|---|---|---|"]
    for row in sweeps:
        lines.append(f"| {row['demo']} | {row['parameter']} | {row['value']} | {row['size']}² | {row['ms']:.2f} "
                     f"| {row['plain_ms']:.2f} | {row['ratio']:.2f}× |")
    lines.append("")
    lines += [f"![{name[:-4]}]({folder}{name})" for name in plots]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
