"""Benchmark: median milliseconds per frame of every lesson, at its defaults and the
variants its manifest lists ([bench] in web/js/lessons/<slug>.toml), next to one
plain pass of the same scene (every object drawn once, opaque, no effect), at
512×512 and 1024×1024 in headless Chromium; how the cost grows with the
parameters its manifest sweeps, at 512×512, and with the canvas's size (its
`sizes`); and the time of the lessons' ray-traced references (SSAO, shadow mapping).

    bash scripts/bench.sh [--frames N] [--lessons SLUG …] [--sizes PX …] [--out DIR]

Writes bench/results.json, bench/results.md and one plot per sweep
(bench/<demo>-<parameter>.png), and puts the tables in docs/benchmarks.md (between its
bench:start and bench:end markers) after a whole run. Each frame is timed in the
page (demo.timeFrames) with a 1×1 readPixels after it, so the GPU work is included.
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

from server.grading.browser import launch  # noqa: E402
from server.lessons.catalog import DEMOS, DEMOS_BY_SLUG  # noqa: E402
from server.local_site import live_server  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "bench"
BENCHMARK_DOC = ROOT / "docs" / "benchmarks.md"
SIZES = (512, 1024)

SWEEP_SIZE = 512
REFERENCE_BUDGET_SECONDS = 30  # a page waits this long at most for its ray-traced reference


def query_value(value) -> str:
    """A manifest's value as the URL spells it (booleans as 1 and 0)."""
    return ("1" if value else "0") if isinstance(value, bool) else str(value)


def variant_name(values: dict) -> str:
    return "&".join(f"{name}={query_value(value)}" for name, value in values.items())


ROUNDS = 6  # the frames of a measurement alternate between the demo and its plain pass


def measure(page, base: str, slug: str, size: int, params: dict, frames: int) -> tuple[float, float]:
    """Median ms per frame of the demo with `params` and of one plain pass of the same
    scene, timed in alternating rounds on one page so that drift in the machine's
    speed touches both alike."""
    query = variant_name({**params, "width": size, "height": size})
    page.goto(f"{base}/demos/{slug}?{query}")
    page.wait_for_function("() => window.demo !== undefined && window.demo.ready !== null")
    page.evaluate("window.demo.ready.then(() => true)")
    per_round = max(1, frames // ROUNDS)
    demo_times, plain_times = [], []
    for _ in range(ROUNDS):
        demo_times += page.evaluate("(frames) => demo.timeFrames(frames)", per_round)
        plain_times += page.evaluate("(frames) => demo.timeFrames(frames, { plain: true })", per_round)
    return statistics.median(demo_times), statistics.median(plain_times)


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
    parser.add_argument("--lessons", nargs="+", choices=list(DEMOS_BY_SLUG), metavar="SLUG",
                        help="time only these lessons (default: all)")
    parser.add_argument("--sizes", nargs="+", type=int, default=list(SIZES), help="canvas sides of the main table")
    parser.add_argument("--out", type=Path, default=OUT, help="folder of the results (docs/benchmarks.md's table: "
                        "only for a whole run into bench/)")
    args = parser.parse_args()
    rows, sweeps = [], []
    lessons = [DEMOS_BY_SLUG[slug] for slug in args.lessons] if args.lessons else [demo for demo in DEMOS if demo.built]
    with live_server() as base, sync_playwright() as playwright:
        browser = launch(playwright)
        page = browser.new_page()
        # Each lesson's manifest ([bench] in web/js/lessons/<slug>.toml) says what to time.
        for demo in lessons:
            variants = {"defaults": {}, **{variant_name(variant.values): variant.values for variant in demo.bench.variants}}
            for size in args.sizes:
                for name, values in variants.items():
                    rows.append(timed(page, base, demo.slug, size, values, args.frames, variant=name))
        for demo in lessons:
            for name, values in demo.bench.sweeps.items():
                for value in values:
                    params = {**demo.bench.sweep_with, name: value}
                    sweeps.append(timed(page, base, demo.slug, SWEEP_SIZE, params, args.frames,
                                        parameter=name, value=query_value(value)))
            for size in demo.bench.sizes:
                sweeps.append(timed(page, base, demo.slug, size, {}, args.frames, parameter="size", value=str(size)))
        renderer = page.evaluate("() => demo.renderer")
        machine = {"browser": browser.version, "renderer": renderer, "cores": os.cpu_count(), "platform": platform.platform()}
        browser.close()
    references = time_references({demo.slug for demo in lessons})
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(
        json.dumps({"machine": machine, "frames": args.frames, "results": rows, "sweeps": sweeps,
                    "references": references}, indent=2) + "\n"
    )
    plots = plot(sweeps, out)
    tables = markdown(rows, machine, args.frames), reference_markdown(references)
    (out / "results.md").write_text(tables[0] + sweep_markdown(sweeps, plots, folder="") + tables[1])
    whole_run = out == OUT and not args.lessons and args.sizes == list(SIZES)
    if whole_run:
        table = tables[0] + sweep_markdown(sweeps, plots, folder="../bench/") + tables[1]
        document = BENCHMARK_DOC.read_text()
        BENCHMARK_DOC.write_text(re.sub(r"(<!-- bench:start -->\n).*?(<!-- bench:end -->)", lambda m: m[1] + table + m[2],
                                 document, flags=re.S))
    print(f"wrote {out / 'results.json'}, {out / 'results.md'}" + (f" and the table in {BENCHMARK_DOC.name}" if whole_run else ""))


def time_references(slugs: set[str]) -> list[dict]:
    """The ray-traced references of the lessons timed (SSAO's ambient occlusion, shadow
    mapping's area light) for their default views, each computed here in one process
    (numpy's element-wise work runs on one core): wall and CPU seconds."""
    from server.references import ambient_occlusion as ao
    from server.references import area_light
    from server.references.ray_scene import DEFAULT_CAMERA, orbit_camera

    jobs = {
        "ssao": (ao.DEFAULT_SIZE, f"{ao.RAYS} rays each, radius {ao.DEFAULT_RADIUS}",
                 lambda camera, size: ao.ray_traced_image(ao.load_scene(), *camera, *size, ao.DEFAULT_RADIUS)),
        "shadow-mapping": (area_light.DEFAULT_SIZE,
                           f"{area_light.SAMPLES} shadow rays each, square light of side {area_light.DEFAULT_LIGHT_SIZE}",
                           lambda camera, size: area_light.visibility_image(
                               area_light.load_scene(), *camera, *size, area_light.DEFAULT_LIGHT,
                               area_light.DEFAULT_LIGHT_SIZE)),
    }
    timed_references = []
    for slug, (size, detail, compute) in jobs.items():
        if slug not in slugs:
            continue
        camera = orbit_camera(**DEFAULT_CAMERA, aspect=size[0] / size[1])
        start, cpu = time.perf_counter(), time.process_time()
        compute(camera, size)
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
        print(f"{slug} reference {size[0]}×{size[1]}: {wall:.2f} s wall, {cpu:.2f} s CPU")
        timed_references.append({"demo": slug, "size": list(size), "detail": detail,
                                 "seconds": round(wall, 2), "cpu_seconds": round(cpu, 2)})
    return timed_references


def reference_markdown(references: list[dict]) -> str:
    paragraphs = [f"The {row['demo']} lesson's ray-traced reference for its default view ({row['size'][0]}×"
                  f"{row['size'][1]} pixels, {row['detail']}): {row['seconds']:.2f} s ({row['cpu_seconds']:.2f} s "
                  f"of CPU), budget {REFERENCE_BUDGET_SECONDS} s on one core." for row in references]
    return "".join(f"\n{paragraph}\n" for paragraph in paragraphs)


def markdown(rows: list[dict], machine: dict, frames: int) -> str:
    lines = [
        f"Median of {frames} frames of the demo and {frames} of its plain pass, alternating in {ROUNDS} rounds on one page; Chromium {machine['browser']}, {machine['renderer']}, {machine['cores']} cores.",
        "",
        "| demo | variant | size | ms/frame | one plain pass (ms) | ratio | budget |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        budget = budgets(DEMOS_BY_SLUG[row["demo"]].bench).get(row["variant"])
        verdict = f"≤ {budget}× {'✓' if row['ratio'] <= budget else '✗'}" if budget else ""
        lines.append(
            f"| {row['demo']} | {row['variant']} | {row['size']}² | {row['ms']:.2f} | {row['plain_ms']:.2f} "
            f"| {row['ratio']:.2f}× | {verdict} |"
        )
    return "\n".join(lines) + "\n"


def budgets(bench) -> dict[str, float]:
    """The budget of each variant that has one, by its name in the table ("defaults" too)."""
    named = {variant_name(variant.values): variant.budget for variant in bench.variants if variant.budget}
    return {"defaults": bench.budget, **named}


def plot(sweeps: list[dict], out: Path) -> list[str]:
    """One PNG per swept parameter: ms per frame against its value, with the plain pass."""
    written = []
    for demo, parameter in dict.fromkeys((row["demo"], row["parameter"]) for row in sweeps):
        points = [row for row in sweeps if (row["demo"], row["parameter"]) == (demo, parameter)]
        figure, axes = plt.subplots(figsize=(5.5, 3.4), dpi=110)
        labels = [row["value"] for row in points]
        axes.plot(labels, [row["ms"] for row in points], marker="o", label=f"{demo}, {parameter}")
        plain_ms = statistics.median(row["plain_ms"] for row in points)
        axes.axhline(plain_ms, color="grey", linestyle="--", label="one plain pass")
        # A sweep made with other values set (`sweep_with`) is held to those values' budget.
        bench = DEMOS_BY_SLUG[demo].bench
        sweep_with = variant_name(bench.sweep_with) if bench.sweep_with and parameter != "size" else "defaults"
        budget = budgets(bench).get(sweep_with)
        if budget:
            axes.axhline(budget * plain_ms, color="#c0392b", linestyle=":", label=f"budget ({budget}×)")
        axes.set_xlabel(parameter)
        axes.set_ylabel("ms per frame" if parameter == "size" else f"ms per frame ({points[0]['size']}²)")
        axes.set_ylim(bottom=0)
        axes.grid(alpha=0.3)
        axes.legend(fontsize=8)
        figure.tight_layout()
        name = f"{demo}-{parameter}.png"
        figure.savefig(out / name)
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
