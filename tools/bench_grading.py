"""Grading latency and throughput, end to end: `python -m server` with its graders, through
the queue, as a student's page sees it (`.venv/bin/python -m tools.bench_grading`).

- latency: one submission at a time to a warm grader (its browser launched, the
  references cached), each with another source, so that each loads a page as a new
  student's code does; from the POST to the poll that sees it done (polled every 50 ms);
- throughput: 20 submissions posted at once, each polled every 500 ms like the page, with
  one and with two graders: from the first POST to the last result.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx2

from server.exercises import Exercise, load_exercises
from tools.live_server import server_process

EXERCISE_ID = "transparency-alpha"  # three configurations at 256×192
CONCURRENT = 20


def sources(exercise: Exercise, count: int, tag: str) -> list[str]:
    """`count` distinct sources: the solution, the starter and the wrong answers, each marked."""
    answers = [exercise.solution_source(), exercise.starter_source(), *(path.read_text() for path in exercise.wrong)]
    return [f"{answers[i % len(answers)]}\n// {tag} {i}\n" for i in range(count)]


def graded(url: str, exercise: Exercise, source: str, poll: float) -> float:
    """Seconds from the POST to the answer that says done."""
    start = time.perf_counter()
    response = httpx2.post(f"{url}/api/exercises/{exercise.id}/submissions", json={"source": source}, timeout=30)
    response.raise_for_status()
    status = f"{url}/api/submissions/{response.json()['id']}"
    while httpx2.get(status, timeout=30).json()["status"] != "done":
        time.sleep(poll)
    return time.perf_counter() - start


def percentile(values: list[float], fraction: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(fraction * (len(ordered) - 1)))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=20, help="single submissions timed for the latency")
    args = parser.parse_args()
    exercise = load_exercises()[EXERCISE_ID]
    width, height = exercise.size
    print(f"Exercise {exercise.id}: {len(exercise.configs)} configurations at {width}×{height}.")
    for graders in (1, 2):
        with tempfile.TemporaryDirectory() as data, server_process(Path(data), graders) as (url, _):
            for source in sources(exercise, 2 * graders, "warm-up"):
                graded(url, exercise, source, 0.05)
            if graders == 1:
                latencies = [graded(url, exercise, source, 0.05) for source in sources(exercise, args.rounds, "one")]
                print(f"latency, one submission at a time ({args.rounds}): p50 {statistics.median(latencies):.2f} s, "
                      f"p95 {percentile(latencies, 0.95):.2f} s, max {max(latencies):.2f} s")
            start = time.perf_counter()
            with ThreadPoolExecutor(max_workers=CONCURRENT) as pool:
                waits = list(pool.map(lambda source: graded(url, exercise, source, 0.5),
                                      sources(exercise, CONCURRENT, "burst")))
            total = time.perf_counter() - start
            print(f"{CONCURRENT} at once, {graders} grader{'s' if graders > 1 else ''}: all graded in {total:.1f} s "
                  f"({CONCURRENT / total:.2f} per second), the longest wait {max(waits):.1f} s")


if __name__ == "__main__":
    main()
