"""The caches a grader process's threads share (server/grading/caches.py), hammered from 8
threads at once: nothing lost or torn, and a value computed once however many ask for it."""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from concurrent.futures import ThreadPoolExecutor

from server.grading import grade
from server.grading.caches import RecentImages, locked_cache

THREADS = 8


def hammer(work, rounds: int = 2000) -> list:
    start = threading.Barrier(THREADS)

    def run(thread: int) -> list:
        start.wait()  # all at once, not one after another as the pool starts them
        return [work(thread, i) for i in range(rounds)]

    with ThreadPoolExecutor(THREADS) as pool:
        return [result for results in pool.map(run, range(THREADS)) for result in results]


def test_recent_images_keep_their_size_and_never_hand_back_another_keys_image():
    images = RecentImages(32)

    def work(thread: int, i: int) -> bool:
        key = f"{thread}:{i % 50}"
        images.put(key, key.encode())
        found = images.get(key)
        return found is None or found == key.encode()  # evicted by another thread, or its own

    assert all(hammer(work))
    assert len(images._images) == 32


def test_a_locked_cache_computes_each_value_once():
    computed: list[int] = []

    @locked_cache()
    def slow_square(n: int) -> int:
        computed.append(n)
        threading.Event().wait(0.001)  # long enough for the others to arrive while it computes
        return n * n

    results = hammer(lambda thread, i: slow_square(i % 10), rounds=50)
    assert results == [(i % 10) ** 2 for _ in range(THREADS) for i in range(50)]
    assert sorted(computed) == list(range(10))


def test_the_comparing_processes_are_started_once(monkeypatch):
    started: list[object] = []

    def start_workers(count: int) -> object:
        started.append(object())
        threading.Event().wait(0.01)
        return started[-1]

    monkeypatch.setattr(grade, "start_workers", start_workers)
    monkeypatch.setattr(grade, "comparer", locked_cache()(grade.comparer.__wrapped__))  # a fresh cache
    pools = hammer(lambda thread, i: grade.comparer(), rounds=5)
    assert len(started) == 1 and all(pool is started[0] for pool in pools)


class InstantRenderer:
    """A grader's renderer that draws at once: only the cache around it is under test."""

    browser_version = "test"

    def render(self, exercise, source, config, limit, size, role="student"):
        import numpy as np

        from server.grading.renderer import Render

        value = int(config["alpha"] * 100)
        return Render(np.full((size[1], size[0], 4), value, np.uint8), None, False, 0.001)


class SlowOrderedDict(OrderedDict):
    """An OrderedDict whose look-ups take a moment: a thread checking for a key and then
    reading it gives the others time to evict it, which an unlocked cache does not survive."""

    def __contains__(self, key) -> bool:
        found = super().__contains__(key)
        time.sleep(0.0002)
        return found

    def move_to_end(self, key, last: bool = True) -> None:
        time.sleep(0.0002)
        super().move_to_end(key, last)


def test_hidden_references_from_8_grader_threads_are_each_their_own(monkeypatch):
    """The grader threads of one process share the hidden references' cache: drawn from
    8 threads at once, with more keys than it keeps, every image is its own key's."""
    from server.exercises.exercise import load_exercises
    from server.site.png import decode_png

    monkeypatch.setattr(grade, "HIDDEN_REFERENCES", RecentImages(32))
    monkeypatch.setattr(grade.HIDDEN_REFERENCES, "_images", SlowOrderedDict())
    exercise = load_exercises()["transparency-alpha"]
    renderer = InstantRenderer()

    def work(thread: int, i: int) -> bool:
        config = {**exercise.configs[0], "alpha": ((thread * 7 + i) % 60) / 100}
        png, _ = grade.solution_image(renderer, exercise, config, (8, 8))
        return int(decode_png(png)[0, 0, 0]) == int(config["alpha"] * 100)

    assert all(hammer(work, rounds=100))
