"""A submission's grade: its renders against the solution's, compared with NVIDIA's FLIP.

Each configuration's mean FLIP f maps to a score: f <= F_EQUAL is 100, f >= F_WRONG is 0,
linear between. The exercise's score is the minimum over its configurations, rounded:
the listed ones and those drawn at random for the submission (hidden_draws: one for each of
the exercise's hidden draws, two by default), each at a canvas size drawn too. They exist
so that a shader right in one view and wrong in another (hard-coded to one camera, right
only for PCF 1×1, fitted to the listed lights or to the listed canvas) does not pass, and
a mean would let two good images carry a wrong one. A hidden draw is kept only where it
tests something: where the solution's image differs from the starter's by more than
F_WRONG (a draw that shows only the sky would pass anything); otherwise another is drawn,
deterministically from the seed, so that a re-grading meets the same ones. The offline
check (hidden_check.py) asks, over 40 seeds per exercise, that every known wrong answer
fail the hidden draws alone on 39 of them at least.

Calibration (`python -m server.grading check --all`, SwiftShader, 256×192): the
solution's FLIP is exactly 0 in every configuration of every exercise (the same renderer
draws the same pixels), and so is every correct rewrite in the folders (`right-*`, 19);
a colour off by one level of rounding in many pixels (`c * 1.0001`) is 0.0010–0.0013.
Each wrong answer's worst configuration is 0.0067 or more (the subtlest: an alpha
truncated to tenths, 0.0067; PCF offsets on the diagonal and the SSAO guard
max(d, 0.1), 0.0091; a 0.05 band kept behind the mirror, 0.0122): docs/grading.md's table.

F_EQUAL = 0.0015 gives rounding differences their 100. F_WRONG = 0.008 puts the pass
mark of 80 at a mean FLIP of 0.0028 at most, twice the rounding (0.0013) and well under
the subtlest mistake: the margin between the lowest right score and the highest wrong
one is 80 points or more in every exercise (check.MIN_MARGIN asks 30).
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable, Iterator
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

from server.exercises.exercise import Exercise
from server.grading.caches import RecentImages, locked_cache
from server.grading.renderer import SOLUTION_TIMEOUT, TIME_LIMIT_FACTOR, TIME_LIMIT_FLOOR, Render, Renderer, site_digest
from server.records.storage import data_dir, write_atomically
from server.site.i18n import both_languages
from server.site.png import decode_png, encode_png
from server.site.workers import start_workers

F_EQUAL = 0.0015
F_WRONG = 0.008
MAX_SOURCE_BYTES = 65536
# A timeout is the student's only if the solution, rendered again on the fresh browser,
# would not have been given a limit this much longer than the one the student had:
# otherwise the machine is what got slower (one render's own noise is well under 1.5×).
CANARY_TOLERANCE = 1.5
MAX_REDRAWS = 12  # draws that show nothing the answer changes, before the exercise is deemed broken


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
    hidden: bool = False  # a configuration drawn at random: its parameters are not shown, its size is
    size: tuple[int, int] | None = None

    def summary(self) -> dict:
        shown = {"hidden": True, "size": list(self.size)} if self.hidden else {"params": self.params}
        return {**shown, "flip": round(self.flip, 6), "score": round(self.score, 2)}


@dataclass
class GradeResult:
    status: str  # "graded" | "compile-error" | "timeout" | "too-large"
    score: int  # 0..100
    passed: bool
    log: str | None  # compile log, or the timeout message
    configs: list[ConfigResult]  # the exercise's configurations in order, then the hidden ones

    def summary(self) -> dict:
        """JSON-able, without the PNG bytes, and without the hidden configurations' parameters."""
        configs = [config.summary() for config in self.configs]
        return {"status": self.status, "score": self.score, "passed": self.passed, "log": self.log, "configs": configs}


@dataclass(frozen=True)
class Graded:
    """One image a submission is graded on: a configuration at a canvas size."""

    config: dict
    size: tuple[int, int]
    hidden: bool


def listed_images(exercise: Exercise) -> list[Graded]:
    """The exercise's configurations at its size."""
    return [Graded(dict(config), exercise.size, False) for config in exercise.configs]


def hidden_draws(renderer: Renderer, exercise: Exercise, seed: str) -> list[tuple[Graded, bytes, float | None]]:
    """The configurations of the exercise's hidden draws for `seed` (the submission's id),
    each with the solution's PNG there and the seconds its render took (None from a cache).
    A draw is kept only where the solution's image and the starter's differ by more than
    F_WRONG; else the next of the seed's draws is tried."""
    kept = []
    for draw in range(len(exercise.hidden.draws)):
        for attempt in range(MAX_REDRAWS):
            config, size = exercise.hidden_draw(f"{seed}:{draw}:{attempt}", draw)
            reference, seconds = solution_image(renderer, exercise, config, size)
            starter = starter_image(renderer, exercise, config, size)
            if comparer().submit(mean_flip, reference, starter).result() > F_WRONG:
                kept.append((Graded(config, size, True), reference, seconds))
                break
        else:
            raise RuntimeError(f"{exercise.id}: {MAX_REDRAWS} hidden draws for {seed!r} in a row show no "
                               "difference between the solution and the starter: widen [hidden]'s ranges")
    return kept


def config_score(flip: float) -> float:
    return float(np.clip(100 * (F_WRONG - flip) / (F_WRONG - F_EQUAL), 0, 100))


def _rgb_unit(image: np.ndarray) -> np.ndarray:
    """FLIP's LDR input: sRGB in [0, 1]; the alpha is dropped, the canvas being opaque."""
    return image[..., :3].astype(np.float32) / 255


def _heat(error_map: np.ndarray) -> np.ndarray:
    heat = np.round(np.clip(error_map, 0, 1) * 255).astype(np.uint8)
    return np.dstack([heat, np.full(heat.shape[:2], 255, np.uint8)])


@locked_cache()
def _no_error_colour() -> np.ndarray:
    """The error map's colour where two images agree: FLIP's own answer for two equal images."""
    flat = np.zeros((8, 8, 3), np.float32)
    return _heat(flip_evaluator.evaluate(flat, flat, "LDR")[0])[0, 0]


def mean_flip(reference: bytes, test: bytes) -> float:
    """Two PNGs' mean FLIP (in a comparing process: FLIP holds the GIL)."""
    return compare(decode_png(reference), decode_png(test))[0]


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
          floor: float = TIME_LIMIT_FLOOR, progress: Callable[[float], None] | None = None,
          verdict_only: bool = False) -> GradeResult:
    """`seed` draws the hidden configurations (the queue gives the submission's id);
    `progress` is told the fraction of the configurations rendered, the hidden ones
    included, after each (the queue shows it to the student). With `verdict_only` the
    grading stops at the first configuration that fails, each compared before the next is
    drawn: for a check that needs only whether a source passes (the mutants' test), never
    for a student, who is shown every configuration.
    Raises Overloaded when the student's shader ran out of time only because the machine
    is busy: the canary, the solution rendered again on the new browser, was slow too."""
    if len(source.encode("utf-8")) > MAX_SOURCE_BYTES:
        return _failed("too-large", _message("grading.too-large", limit=MAX_SOURCE_BYTES // 1024))
    count = len(exercise.configs) + len(exercise.hidden.draws)
    listed_limit = renderer.time_limit(exercise, floor)
    # Each configuration is compared in another process while the browser draws the next one.
    comparisons = []
    for image, reference, solution_seconds in to_grade(renderer, exercise, seed):
        # A hidden configuration was not calibrated: the solution's own render of it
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
        comparisons.append(comparer().submit(scored, image, reference, render.image))
        if verdict_only and round(comparisons[-1].result().score) < exercise.pass_mark:
            break  # the minimum is below the pass mark whatever the rest score
        if progress is not None:
            progress(len(comparisons) / count)
    configs = [future.result() for future in comparisons]
    score = round(min(config.score for config in configs))
    return GradeResult(status="graded", score=score, passed=score >= exercise.pass_mark, log=None, configs=configs)


def to_grade(renderer: Renderer, exercise: Exercise, seed: str) -> Iterator[tuple[Graded, bytes, float | None]]:
    """The listed configurations with the solution's images, then the hidden draws. These are
    drawn only once the student's shader has rendered the listed ones: a source that does
    not compile costs one render, not the dozen of the hidden draws' solution and starter."""
    for image in listed_images(exercise):
        yield (image, *solution_image(renderer, exercise, image.config, image.size))
    yield from hidden_draws(renderer, exercise, seed)


@locked_cache()
def comparer() -> ProcessPoolExecutor:
    """The comparing processes, started once whichever grader thread asks first."""
    return start_workers(COMPARING_PROCESSES)


def scored(image: Graded, reference: bytes, render: np.ndarray) -> ConfigResult:
    flip, heatmap = compare(decode_png(reference), render)
    return ConfigResult(dict(image.config), flip, config_score(flip), encode_png(render), reference,
                        encode_png(heatmap), image.hidden, image.size)


def reference_key(exercise: Exercise, config: dict, size: tuple[int, int], browser_version: str,
                  role: str = "solution") -> str:
    """A content hash of everything the solution's (or, as `role`, the starter's) image
    depends on: an edited lesson, shader, configuration or binding of uniforms, or another
    Chromium, is another key, never a stale image."""
    described = {"config": config, "size": list(size), "lesson": exercise.lesson, "shader": exercise.shader,
                 "uniforms": exercise.uniforms(), "browser": browser_version}
    source = exercise.solution if role == "solution" else exercise.starter
    if role != "solution":
        described["role"] = role
    digest = hashlib.sha256(site_digest() + source.read_bytes() + json.dumps(described, sort_keys=True).encode())
    return digest.hexdigest()[:32]


def reference_path(exercise: Exercise, key: str) -> Path:
    return data_dir() / "exercise-references" / exercise.id / f"{key}.png"


# The hidden configurations' images of the solution and the starter, by key: new for each
# submission, so they are kept in memory (for a submission graded again after a deferral),
# not on disk; the result keeps its own copy of the solution's PNG.
HIDDEN_REFERENCES = RecentImages(64)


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
    cached = None if listed else HIDDEN_REFERENCES.get(key)
    if cached is not None:
        return cached, None
    render = _drawn(renderer, exercise, "solution", config, size)
    png = encode_png(render.image)
    if listed:
        write_atomically(path, png)
    else:
        HIDDEN_REFERENCES.put(key, png)
    return png, render.seconds


def starter_image(renderer: Renderer, exercise: Exercise, config: dict, size: tuple[int, int]) -> bytes:
    """The starter's PNG in `config` at `size`: what an answer that changes nothing draws."""
    key = reference_key(exercise, config, size, renderer.browser_version, role="starter")
    cached = HIDDEN_REFERENCES.get(key)
    if cached is not None:
        return cached
    png = encode_png(_drawn(renderer, exercise, "starter", config, size).image)
    HIDDEN_REFERENCES.put(key, png)
    return png


def _drawn(renderer: Renderer, exercise: Exercise, role: str, config: dict, size: tuple[int, int]) -> Render:
    """The solution's or the starter's render, on the page of its role that keeps it compiled."""
    source = exercise.solution_source() if role == "solution" else exercise.starter_source()
    render = renderer.render(exercise, source, config, SOLUTION_TIMEOUT, size, role=role)
    if render.image is None:
        problem = "timed out" if render.timed_out else render.log
        raise RuntimeError(f"the {role} of {exercise.id} does not render in {config} at {size}: {problem}")
    return render
