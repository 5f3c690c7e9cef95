"""The image comparison itself: what it accepts, what it rejects, when it refuses."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest

import tests.expected_images as expected_images
from server.site.png import read_png, write_png
from tests.expected_images import WINDOW_CAP, check_expected, compare


def image(value=128, size=64) -> np.ndarray:
    picture = np.full((size, size, 4), value, np.uint8)
    picture[..., 3] = 255
    return picture


def test_small_noise_everywhere_is_accepted():
    noisy = image().astype(int) + np.random.default_rng(7).integers(-3, 4, (64, 64, 4))
    assert compare(noisy.clip(0, 255).astype(np.uint8), image()).matches


def test_a_concentrated_error_fails_even_if_tiny_overall():
    broken = image()
    broken[10:13, 10:12, :3] = 0  # 6 pixels: under 0.2 % of the image, all in one window
    result = compare(broken, image())
    assert not result.matches and result.worst_window == 6 and result.differing == 6


def test_the_same_number_of_scattered_pixels_passes():
    scattered = image()
    for index in range(WINDOW_CAP + 2):
        scattered[index * 11 % 64, index * 23 % 64, :3] = 0
    result = compare(scattered, image())
    assert result.differing == WINDOW_CAP + 2 and result.matches


def test_a_different_size_never_matches():
    assert not compare(image(size=32), image()).matches


def test_png_round_trip(tmp_path):
    picture = np.random.default_rng(3).integers(0, 256, (17, 23, 4), dtype=np.uint8)
    write_png(tmp_path / "x.png", picture)
    assert (read_png(tmp_path / "x.png") == picture).all()


def fake_config(update: bool):
    return SimpleNamespace(getoption=lambda name: update)


@pytest.fixture
def expected_dir(tmp_path, monkeypatch):
    monkeypatch.setattr(expected_images, "EXPECTED_DIR", tmp_path / "expected")
    monkeypatch.setattr(expected_images, "FAILURES_DIR", tmp_path / "failures")
    monkeypatch.setattr(expected_images, "RENDERER_FILE", tmp_path / "expected" / "renderer.json")
    return tmp_path


def test_update_records_then_refuses_another_renderer(expected_dir):
    check_expected(fake_config(True), "scene", image(), "SwiftShader A")
    recorded = json.loads((expected_dir / "expected" / "renderer.json").read_text())
    assert recorded == {"renderer": "SwiftShader A"}
    with pytest.raises(pytest.fail.Exception, match="refusing"):
        check_expected(fake_config(True), "scene", image(0), "Some GPU")
    assert (read_png(expected_dir / "expected" / "scene.png") == image()).all(), "nothing was overwritten"


def test_a_failure_writes_actual_expected_and_diff(expected_dir):
    check_expected(fake_config(True), "scene", image(), "SwiftShader A")
    with pytest.raises(pytest.fail.Exception, match="scene"):
        check_expected(fake_config(False), "scene", image(0), "SwiftShader A")
    assert sorted(path.name for path in (expected_dir / "failures" / "scene").iterdir()) == [
        "actual.png", "diff.png", "expected.png"
    ]
