"""Grading latency, throughput, status cost and the graders' memory, end to end:
`python -m server` with its graders, through the queue, as a student's page sees it
(`.venv/bin/python -m tools.bench_grading`; beside a busy machine:
`bash ../shared/tools/with-load.sh .venv/bin/python -m tools.bench_grading --only burst`).

- latency: one submission at a time to a warm grader (its browser launched, its lesson
  pages loaded, the references cached), each a new source, from the POST to the poll
  that sees it done (polled every 50 ms);
- burst: BURST submissions posted at once, mixed over every exercise (the solution, the
  starter and the wrong answers of each, every one a new source, each from its own
  student), polled as the page polls (every 500 ms, a quarter of a second more for each
  place ahead, at most 5 s: web/js/exercise.js), with one and with two graders: from the
  first POST to the last result; every solution must score 100;
- status: the cost of GET /api/submissions/<id> with 10, 100 and 1000 submissions
  pending (a server with no grader, so that they stay pending);
- memory: the proportional set size (PSS) of the grader's browser processes after 10,
  100 and 500 submissions, which must stay within 20 % of the figure at 10.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
import uuid
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx2

from server.exercises.exercise import Exercise, load_exercises
from server.grading.routes import CLIENT_COOKIE
from tools.live_server import server_process

LATENCY_EXERCISE = "transparency-alpha"  # three configurations at 256×192
BURST = 60
STATUS_PENDING = (10, 100, 1000)
MEMORY_AFTER = (10, 100, 500)
MEMORY_GROWTH = 1.2


def answers(exercise: Exercise) -> list[tuple[str, str]]:
    """(name, source) of every known answer of the exercise, the solution first."""
    wrong = [(path.stem, path.read_text()) for path in exercise.wrong]
    return [("solution", exercise.solution_source()), ("starter", exercise.starter_source()), *wrong]


def mixed(exercises: list[Exercise], count: int, tag: str) -> list[tuple[Exercise, str, str]]:
    """`count` submissions, the exercises in turn and each one's answers in turn, each made a
    new source: any ten of them reach all five lessons' pages."""
    pools = [[(exercise, name, source) for name, source in answers(exercise)] for exercise in exercises]
    picked = (pools[i % len(pools)][(i // len(pools)) % len(pools[i % len(pools)])] for i in range(count))
    return [(exercise, name, f"{source}\n// {tag} {i}\n") for i, (exercise, name, source) in enumerate(picked)]


def post(url: str, exercise: Exercise, source: str) -> str:
    cookies = {CLIENT_COOKIE: uuid.uuid4().hex}  # one student each: the per-client limit is not measured here
    response = httpx2.post(f"{url}/api/exercises/{exercise.id}/submissions", json={"source": source},
                           cookies=cookies, timeout=30)
    response.raise_for_status()
    return response.json()["id"]


def page_poll(answer: dict) -> float:
    """The exercise page's pause before it asks again (web/js/exercise.js: pollDelay)."""
    return min(5.0, 0.5 + 0.25 * answer["position"]) if answer["status"] == "queued" else 0.5


def graded(url: str, exercise: Exercise, source: str, poll: float | None) -> tuple[float, dict]:
    """Seconds from the POST to the answer that says done, and the result; polled every
    `poll` seconds, or as the page polls (None)."""
    start = time.perf_counter()
    status = f"{url}/api/submissions/{post(url, exercise, source)}"
    while (answer := httpx2.get(status, timeout=30).json())["status"] != "done":
        time.sleep(page_poll(answer) if poll is None else poll)
    return time.perf_counter() - start, answer["result"]


def percentile(values: list[float], fraction: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(fraction * (len(ordered) - 1)))]


def warm_up(url: str, exercises: list[Exercise], graders: int) -> None:
    """Every grader's browser launched and calibrated, every reference rendered."""
    for exercise, _, source in mixed(exercises, len(exercises) * 2 * graders, "warm-up"):
        graded(url, exercise, source, 0.05)


def latency(url: str, exercise: Exercise, rounds: int) -> None:
    times = [graded(url, exercise, source, 0.05)[0] for _, _, source in mixed([exercise], rounds, "one")]
    print(f"latency, one submission at a time ({rounds}, {exercise.id}): p50 {statistics.median(times):.2f} s, "
          f"p95 {percentile(times, 0.95):.2f} s, max {max(times):.2f} s")


def burst(url: str, exercises: list[Exercise], graders: int) -> None:
    submissions = mixed(exercises, BURST, "burst")
    start = time.perf_counter()
    with ThreadPoolExecutor(max_workers=BURST) as pool:
        outcomes = list(pool.map(lambda item: graded(url, item[0], item[2], None), submissions))
    total = time.perf_counter() - start
    solutions = [result for (_, name, _), (_, result) in zip(submissions, outcomes) if name == "solution"]
    full_marks = sum(result["score"] == 100 for result in solutions)
    statuses = Counter(result["status"] for _, result in outcomes)
    print(f"{BURST} at once over {len(exercises)} exercises, {graders} grader{'s' if graders > 1 else ''}: "
          f"all graded in {total:.1f} s ({BURST / total:.2f} per second), the longest wait "
          f"{max(wait for wait, _ in outcomes):.1f} s; solutions scoring 100: {full_marks} of {len(solutions)} "
          f"(statuses: {', '.join(f'{status} {count}' for status, count in sorted(statuses.items()))})")
    if full_marks != len(solutions):
        raise SystemExit("a solution did not score 100: " + repr([r for r in solutions if r["score"] != 100]))


def status_cost(exercise: Exercise) -> None:
    """With no grader, submissions stay pending; each status is timed 50 times."""
    os.environ["REALISMO_MAX_QUEUE"] = str(2 * max(STATUS_PENDING))  # the server's own cap is 500
    for pending in STATUS_PENDING:
        with tempfile.TemporaryDirectory() as data, server_process(Path(data), 0) as (url, _):
            ids = [post(url, exercise, f"// {i}") for i in range(pending)]
            with httpx2.Client(timeout=30) as client:
                times = []
                for submission in (ids[-1], ids[len(ids) // 2]) * 25:
                    start = time.perf_counter()
                    assert client.get(f"{url}/api/submissions/{submission}").json()["status"] == "queued"
                    times.append(time.perf_counter() - start)
            print(f"status with {pending} pending: median {1000 * statistics.median(times):.1f} ms, "
                  f"max {1000 * max(times):.1f} ms")


def grader_browsers_pss(server_pid: int) -> int:
    """Bytes: the PSS of the graders' browsers (each process under the server whose command
    line carries a grader's marker) and of every process under them (renderers, GPU)."""
    marked = [pid for pid in _descendants(server_pid) if b"--realismo-grader=" in _command(pid)]
    total = 0
    for pid in set().union(*(_descendants(root) for root in marked)):
        try:
            rollup = Path(f"/proc/{pid}/smaps_rollup").read_text()
        except OSError:  # it has just exited
            continue
        total += next(int(line.split()[1]) * 1024 for line in rollup.splitlines() if line.startswith("Pss:"))
    return total


def _command(pid: int) -> bytes:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return b""


def _descendants(root: int) -> set[int]:
    parents = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                parents[int(entry.name)] = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except OSError:
                pass
    tree, grown = {root}, True
    while grown:
        children = {pid for pid, parent in parents.items() if parent in tree} - tree
        tree |= children
        grown = bool(children)
    return tree


def memory(exercises: list[Exercise]) -> None:
    with tempfile.TemporaryDirectory() as data, server_process(Path(data), 1) as (url, process):
        warm_up(url, exercises, 1)
        done = 0
        figures = {}
        for mark in MEMORY_AFTER:
            for exercise, _, source in mixed(exercises, mark - done, f"memory {mark}"):
                graded(url, exercise, source, 0.05)
            done = mark
            figures[mark] = grader_browsers_pss(process.pid)
            print(f"grader browser PSS after {mark} submissions: {figures[mark] / 2**20:.0f} MiB", flush=True)
        growth = max(figures.values()) / figures[MEMORY_AFTER[0]]
        print(f"largest / after {MEMORY_AFTER[0]}: {growth:.2f} (budget {MEMORY_GROWTH})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=20, help="single submissions timed for the latency")
    parser.add_argument("--only", choices=("latency", "burst", "status", "memory"), action="append",
                        help="run only these parts (repeatable)")
    args = parser.parse_args()
    parts = set(args.only or ("latency", "burst", "status", "memory"))
    exercises = list(load_exercises().values())
    first = next(exercise for exercise in exercises if exercise.id == LATENCY_EXERCISE)
    for graders in (1, 2):
        if not parts & {"latency", "burst"} or (graders == 2 and "burst" not in parts):
            continue
        with tempfile.TemporaryDirectory() as data, server_process(Path(data), graders) as (url, _):
            warm_up(url, exercises, graders)
            if graders == 1 and "latency" in parts:
                latency(url, first, args.rounds)
            if "burst" in parts:
                burst(url, exercises, graders)
    if "status" in parts:
        status_cost(first)
    if "memory" in parts:
        memory(exercises)


if __name__ == "__main__":
    main()
