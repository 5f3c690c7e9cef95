"""`python -m server.grading.grader --site http://HOST:PORT --workers N` runs extra grading workers.

They take submissions from the queue that the server fills: with the default SqliteHuey,
on the server's machine (the same REALISMO_DATA); with REALISMO_QUEUE=redis://host:port/db,
on any machine that reaches that Redis and the site (`--site`, whose pages they render).
Each worker thread keeps one warm Chromium. Ctrl-C stops them after the grading under way;
a worker killed mid-grading loses nothing: the server grades that submission again.
"""

from __future__ import annotations

import argparse
import logging

from server.exercises.exercise import ExerciseError, load_exercises
from server.grading.queue import GradingQueue
from server.site.settings import SettingsError, load_settings


def main() -> None:
    parser = argparse.ArgumentParser(description="Grade the Realismo visual exercises' submissions.")
    parser.add_argument("--site", required=True, help="the site's address, e.g. http://127.0.0.1:8000")
    parser.add_argument("--workers", type=int, default=1, help="grading threads, each with its own Chromium")
    args = parser.parse_args()
    if args.workers < 1:
        parser.error("--workers must be 1 or more")
    try:
        load_settings()  # every REALISMO_* variable checked before any work is taken
        exercises = load_exercises()
    except (ExerciseError, SettingsError) as error:
        raise SystemExit(f"Realismo visual grader will not start: {error}") from None
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(message)s")
    queue = GradingQueue(exercises)
    queue.consumer(args.site.rstrip("/"), args.workers, embedded=False).run()


if __name__ == "__main__":
    main()
