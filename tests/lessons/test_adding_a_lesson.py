"""A sixth lesson, added by the documented steps alone (docs/lessons.md, «Añadir una lección / Adding a lesson»).

The site is copied; the files of tests/fixtures/sixth-lesson/ go where their paths
say and its messages are appended to the catalog; nothing else is touched. The copy
then serves the lesson with its panel, listing, info(), stencil and depth views,
passes axe and the checks of every lesson page, renders its thumbnail, and the
benchmark times it.
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import urllib.request
from pathlib import Path

import numpy as np
import pytest

from server.site.paths import ROOT
from tests.browser_page import DemoPage
from tests.site.test_accessibility import assert_no_blocking, axe_violations

FIXTURE = Path(__file__).parents[1] / "fixtures" / "sixth-lesson"
SLUG = "phong-sphere"
COPIED = ("server", "web", "tools", "scripts", "pyproject.toml", "README.md")
LINKED = ("node_modules", "build")  # installed by scripts/setup.sh, not part of what a lesson adds


def add_lesson(site: Path) -> None:
    """The documented steps: write the lesson's files, add its messages."""
    for source in FIXTURE.rglob("*"):
        relative = source.relative_to(FIXTURE)
        if source.is_file() and relative.parts[0] in ("web", "server"):
            (site / relative).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(source, site / relative)
    with (site / "server" / "messages.toml").open("a", encoding="utf-8") as catalog:
        catalog.write((FIXTURE / "messages.toml").read_text(encoding="utf-8"))


def run(site: Path, *arguments: str, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *arguments], cwd=site, capture_output=True, text=True, check=False,
                          env={**os.environ, "PYTHONPATH": str(site)}, **kwargs)


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    site = tmp_path_factory.mktemp("site")
    for name in COPIED:
        source = ROOT / name
        if source.is_dir():
            shutil.copytree(source, site / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copyfile(source, site / name)
    for name in LINKED:
        (site / name).symlink_to(ROOT / name)
    add_lesson(site)
    return site


@pytest.fixture(scope="module")
def site_url(site, tmp_path_factory):
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    data = tmp_path_factory.mktemp("data")
    process = subprocess.Popen(
        [sys.executable, "-m", "server", "--port", str(port), "--graders", "0"], cwd=site,
        env={**os.environ, "PYTHONPATH": str(site), "REALISMO_DATA": str(data)},
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )
    # The server prints its address once the app is built; uvicorn then logs when it listens.
    for line in process.stdout:
        if "Uvicorn running" in line or process.poll() is not None:
            break
    assert process.poll() is None, f"the copy's server did not start:\n{process.stdout.read()}"
    yield f"http://127.0.0.1:{port}"
    process.terminate()
    process.wait(timeout=10)


def test_the_api_and_the_index_list_the_new_lesson(site_url):
    with urllib.request.urlopen(f"{site_url}/api/demos") as response:
        demos = {demo["slug"]: demo for demo in json.load(response)["demos"]}
    assert list(demos)[-1] == SLUG and len(demos) == 6
    assert [param["name"] for param in demos[SLUG]["params"]][0] == "shininess"
    with urllib.request.urlopen(f"{site_url}/") as response:
        assert f'href="/demos/{SLUG}?lang=es"' in response.read().decode()


def test_the_new_lesson_has_its_panel_listing_info_and_buffer_views(browser, site_url):
    context = browser.new_context(viewport={"width": 1000, "height": 800}, device_scale_factor=1, locale="es-ES")
    demo = DemoPage(context, site_url)
    try:
        demo.open(SLUG, fresh=True, width=96, height=64)
        page = demo.page
        control = page.locator("#demo-panel [name=shininess]").first
        assert control.count() == 1 and page.locator("#demo-panel").inner_text().count("Brillo (exponente de Phong)")
        listing = page.locator("section.listings").inner_text()
        assert "js/lessons/phong-sphere.js · drawScene" in listing and "phong.setObject" in listing
        assert "shaders/phong.frag" in listing
        info = page.evaluate("() => window.demo.info()")
        assert info["canvas"] == [96, 64] and [o["name"] for o in info["objects"]] == ["floor", "ball"]
        assert info["objects"][1]["material"]["shininess"] == 32
        colour = demo.snapshot()  # a WebGL 2 context on SwiftShader, and not blank

        demo.set(shininess=4)
        assert not np.array_equal(demo.snapshot(), colour)  # the parameter reaches the shader
        demo.set(buffer="stencil")
        counts = page.evaluate("() => window.demo.info().stencilView.counts")
        assert counts[0] == 96 * 64  # one Phong pass writes no stencil
        demo.set(buffer="depth")
        depth = demo.snapshot()
        assert np.all(depth[..., 0] == depth[..., 1]) and not np.array_equal(depth, colour)  # depths, in grey

        demo.open(SLUG, fresh=True)
        assert_no_blocking(axe_violations(page))
        demo.assert_clean()
    finally:
        context.close()


def test_the_thumbnail_and_the_benchmark_take_the_new_lesson(site, tmp_path):
    thumbnails = run(site, "-m", "tools.thumbnails", "--lessons", SLUG, timeout=300)
    assert thumbnails.returncode == 0, thumbnails.stderr
    assert (site / "web" / "img" / "thumbs" / f"{SLUG}.png").is_file()
    bench = run(site, "-m", "tools.bench", "--lessons", SLUG, "--sizes", "64", "--frames", "2",
                "--out", str(tmp_path), timeout=300)
    assert bench.returncode == 0, bench.stderr
    results = json.loads((tmp_path / "results.json").read_text())
    assert [(row["demo"], row["variant"]) for row in results["results"]] == [(SLUG, "defaults"), (SLUG, "shininess=4")]
    assert "| phong-sphere | defaults | 64² |" in (tmp_path / "results.md").read_text()
    assert "≤ 1.5×" in (tmp_path / "results.md").read_text()
