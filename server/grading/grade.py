"""A submission's grade: its renders against the solution's, compared with NVIDIA's FLIP.

Each configuration's mean FLIP f maps to a score: f <= F_EQUAL is 100, f >= F_WRONG is 0,
linear between. The exercise's score is the minimum over its configurations, rounded:
the listed ones and one drawn at random for the submission (graded_images). They exist
so that a shader right in one view and wrong in another (hard-coded to one camera, right
only for PCF 1×1, fitted to the listed lights) does not pass, and a mean would let two
good images carry a wrong one.

Calibration (`python -m server.grading check --all`, SwiftShader, 256×192): the
solution's FLIP is exactly 0 in every configuration of every exercise (the same renderer
draws the same pixels), and so is every correct rewrite in the folders (`right-*`, 19);
a colour off by one level of rounding in many pixels (`c * 1.0001`) is 0.0010–0.0013.
Each wrong answer's worst configuration is 0.0067 or more (the subtlest: an alpha
truncated to tenths, 0.0067; PCF offsets on the diagonal and the SSAO guard
max(d, 0.1), 0.0091; a 0.05 band kept behind the mirror, 0.0122): the README's table.

F_EQUAL = 0.0015 gives rounding differences their 100. F_WRONG = 0.008 puts the pass
mark of 80 at a mean FLIP of 0.0028 at most, twice the rounding (0.0013) and well under
the subtlest mistake: the margin between the lowest right score and the highest wrong
one is 80 points or more in every exercise (check.MIN_MARGIN asks 30).
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from collections import OrderedDict
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

# One comparison is one thread: FLIP's OpenMP threads, spinning against Chromium's for
# two cores, compared twice as slowly as one thread did (0.25 s against 0.11 s).
os.environ.setdefault("OMP_NUM_THREADS", "1")
# FLIP holds the GIL while it runs (measured: a Python thread beside it stops for as long),
# so comparing in a thread of the grader stalled the browser's messages (each render took
# 0.13 s instead of 0.04 s): the comparisons run in processes of their own, started once.
COMPARING_PROCESSES = 2

import flip_evaluator  # noqa: E402  (after OMP_NUM_THREADS, which OpenMP reads when it loads)
import numpy as np

from server.exercises import Exercise
from server.grading.renderer import SOLUTION_TIMEOUT, TIME_LIMIT_FACTOR, TIME_LIMIT_FLOOR, Renderer, site_digest
from server.i18n import both_languages
from server.png import decode_png, encode_png
from server.storage import data_dir, write_atomically
from server.workers import start_workers

F_EQUAL = 0.0015
F_WRONG = 0.008
MAX_SOURCE_BYTES = 65536
# A timeout is the student's only if the solution, rendered again on the fresh browser,
# would not have been given a limit this much longer than the one the student had:
# otherwise the machine is what got slower (one render's own noise is well under 1.5×).
CANARY_TOLERANCE = 1.5


class Overloaded(Exception):
    """The machine, not the shader, was slow: the submission is to be graded again later."""


@dataclass
class ConfigResult:
    params: dict
    flip: float
    score: float
    image: bytes  # PNGs: the student's render, the solution's, and the FLIP error map (magma)
    reference: bytes
    heatmap: bytes
    hidden: bool = False  # the configuration drawn at random: its parameters are not shown

    def summary(self) -> dict:
        shown = {"hidden": True} if self.hidden else {"params": self.params}
        return {**shown, "flip": round(self.flip, 6), "score": round(self.score, 2)}


@dataclass
class GradeResult:
    status: str  # "graded" | "compile-error" | "timeout" | "too-large"
    score: int  # 0..100
    passed: bool
    log: str | None  # compile log, or the timeout message
    configs: list[ConfigResult]  # the exercise's configurations in order, then the hidden one

    def summary(self) -> dict:
        """JSON-able, without the PNG bytes, and without the hidden configuration's parameters."""
        configs = [config.summary() for config in self.configs]
        return {"status": self.status, "score": self.score, "passed": self.passed, "log": self.log, "configs": configs}


@dataclass(frozen=True)
class Graded:
    """One image a submission is graded on: a configuration at a canvas size."""

    config: dict
    size: tuple[int, int]
    hidden: bool


def graded_images(exercise: Exercise, seed: str) -> list[Graded]:
    """The exercise's configurations at its size, then the one drawn for `seed` (the
    submission's id) at the second size."""
    listed = [Graded(dict(config), exercise.size, False) for config in exercise.configs]
    return [*listed, Graded(exercise.hidden_config(seed), exercise.hidden.size, True)]


def config_score(flip: float) -> float:
    return float(np.clip(100 * (F_WRONG - flip) / (F_WRONG - F_EQUAL), 0, 100))


def _rgb_unit(image: np.ndarray) -> np.ndarray:
    """FLIP's LDR input: sRGB in [0, 1]; the alpha is dropped, the canvas being opaque."""
    return image[..., :3].astype(np.float32) / 255


def _heat(error_map: np.ndarray) -> np.ndarray:
    heat = np.round(np.clip(error_map, 0, 1) * 255).astype(np.uint8)
    return np.dstack([heat, np.full(heat.shape[:2], 255, np.uint8)])


@functools.cache
def _no_error_colour() -> np.ndarray:
    """The error map's colour where two images agree: FLIP's own answer for two equal images."""
    flat = np.zeros((8, 8, 3), np.float32)
    return _heat(flip_evaluator.evaluate(flat, flat, "LDR")[0])[0, 0]


def compare(reference: np.ndarray, test: np.ndarray) -> tuple[float, np.ndarray]:
    """Mean FLIP of two RGBA images and its error map (magma colours) as an opaque RGBA image.
    Equal pixels are FLIP 0 everywhere, which FLIP itself would take 60 ms to say at 256×192."""
    if np.array_equal(reference[..., :3], test[..., :3]):
        return 0.0, np.broadcast_to(_no_error_colour(), reference.shape).copy()
    error_map, mean, _ = flip_evaluator.evaluate(_rgb_unit(reference), _rgb_unit(test), "LDR")
    return float(mean), _heat(error_map)


def _failed(status: str, log: str | None) -> GradeResult:
    return GradeResult(status=status, score=0, passed=False, log=log, configs=[])


def _message(key: str, **values: object) -> str:
    """A log line the student reads, in both languages (the grader does not know the page's)."""
    return " / ".join(text.format(**values) for text in both_languages(key).values())


def grade(renderer: Renderer, exercise: Exercise, source: str, seed: str,
          floor: float = TIME_LIMIT_FLOOR, progress: Callable[[float], None] | None = None) -> GradeResult:
    """`seed` draws the hidden configuration (the queue gives the submission's id);
    `progress` is told the fraction of the configurations rendered, the hidden one
    included, after each (the queue shows it to the student).
    Raises Overloaded when the student's shader ran out of time only because the machine
    is busy: the canary, the solution rendered again on the new browser, was slow too."""
    if len(source.encode("utf-8")) > MAX_SOURCE_BYTES:
        return _failed("too-large", _message("grading.too-large", limit=MAX_SOURCE_BYTES // 1024))
    images = graded_images(exercise, seed)
    references = [solution_image(renderer, exercise, image.config, image.size) for image in images]
    listed_limit = renderer.time_limit(exercise, floor)
    # Each configuration is compared in another process while the browser draws the next one.
    scored = []
    for image, (reference, solution_seconds) in zip(images, references):
        # The hidden configuration was not calibrated: the solution's own render of it
        # (when it was not cached) may give it a longer limit, never a shorter one.
        limit = max(listed_limit, TIME_LIMIT_FACTOR * (solution_seconds or 0.0))
        render = renderer.render(exercise, source, image.config, limit, image.size)
        if render.timed_out:
            canary = renderer.calibrate(exercise)
            if TIME_LIMIT_FACTOR * canary > CANARY_TOLERANCE * listed_limit:
                raise Overloaded(f"the solution took {canary:.2f} s against a limit of {listed_limit:.2f} s")
            return _failed("timeout", _message("grading.timeout", seconds=f"{limit:.1f}"))
        if render.image is None:
            return _failed("compile-error", render.log)
        scored.append(_comparer().submit(_scored, image, reference, render.image))
        if progress is not None:
            progress(len(scored) / len(images))
    configs = [future.result() for future in scored]
    score = round(min(config.score for config in configs))
    return GradeResult(status="graded", score=score, passed=score >= exercise.pass_mark, log=None, configs=configs)


@functools.cache
def _comparer() -> ProcessPoolExecutor:
    return start_workers(COMPARING_PROCESSES)


def _scored(image: Graded, reference: bytes, render: np.ndarray) -> ConfigResult:
    flip, heatmap = compare(decode_png(reference), render)
    return ConfigResult(dict(image.config), flip, config_score(flip), encode_png(render), reference,
                        encode_png(heatmap), image.hidden)


def reference_key(exercise: Exercise, config: dict, size: tuple[int, int], browser_version: str) -> str:
    """A content hash of everything the solution's image depends on: an edited lesson,
    solution, configuration or binding of uniforms, or another Chromium, is another key,
    never a stale image."""
    described = json.dumps({"config": config, "size": list(size), "lesson": exercise.lesson, "shader": exercise.shader,
                            "uniforms": exercise.uniforms(), "browser": browser_version}, sort_keys=True)
    digest = hashlib.sha256(site_digest() + exercise.solution.read_bytes() + described.encode())
    return digest.hexdigest()[:32]


def reference_path(exercise: Exercise, key: str) -> Path:
    return data_dir() / "exercise-references" / exercise.id / f"{key}.png"


# The hidden configurations' references, by key: one per submission, so they are kept in
# memory (for a submission graded again after a deferral), not on disk; the result keeps
# its own copy of the PNG.
HIDDEN_REFERENCES = 32
_hidden_references: OrderedDict[str, bytes] = OrderedDict()


def listed_reference(renderer: Renderer, exercise: Exercise, index: int) -> bytes:
    """The PNG of the solution in the exercise's configuration `index`, cached on disk (REALISMO_DATA)."""
    return solution_image(renderer, exercise, dict(exercise.configs[index]), exercise.size)[0]


def solution_image(renderer: Renderer, exercise: Exercise, config: dict, size: tuple[int, int]) -> tuple[bytes, float | None]:
    """The solution's PNG in `config` at `size`, and the seconds its render took (None when
    it came from a cache). A listed configuration's is kept on disk, another's in memory."""
    key = reference_key(exercise, config, size, renderer.browser_version)
    listed = config in exercise.configs and tuple(size) == exercise.size
    path = reference_path(exercise, key)
    if listed and path.is_file():
        return path.read_bytes(), None
    if not listed and key in _hidden_references:
        _hidden_references.move_to_end(key)
        return _hidden_references[key], None
    render = renderer.render(exercise, exercise.solution_source(), config, SOLUTION_TIMEOUT, size, role="solution")
    if render.image is None:
        problem = "timed out" if render.timed_out else render.log
        raise RuntimeError(f"the solution of {exercise.id} does not render in {config} at {size}: {problem}")
    png = encode_png(render.image)
    if listed:
        write_atomically(path, png)
    else:
        _hidden_references[key] = png
        while len(_hidden_references) > HIDDEN_REFERENCES:
            _hidden_references.popitem(last=False)
    return png, render.seconds
