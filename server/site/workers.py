"""Worker processes that end with the server: the ray-traced references' (server/references/jobs.py)
and the grader's FLIP comparisons (server/grading/grade.py).

spawn, not fork: the server's threads, event loop and browsers must not be copied into
a worker.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from concurrent.futures import ProcessPoolExecutor

PARENT_POLL_SECONDS = 0.5


def _watch_parent(parent: int) -> None:
    """Run in each worker as it starts: ends it when the process that started it is gone.

    The worker waits for jobs on a pipe whose other end it holds too, so its parent's death
    never reaches it; and it holds the resource tracker's pipe, which therefore ends only
    with it. A dead parent's children are adopted by another process, so getppid()
    changes; prctl(PR_SET_PDEATHSIG) would not do: it fires when the *thread* that spawned
    the worker ends, and the server's request threads come and go.
    """

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_SECONDS)
        os._exit(1)  # not sys.exit: the main thread is blocked on the job pipe; what they write is atomic

    threading.Thread(target=watch, name="watch-parent", daemon=True).start()


def start_workers(count: int) -> ProcessPoolExecutor:
    return ProcessPoolExecutor(max_workers=count, mp_context=multiprocessing.get_context("spawn"),
                               initializer=_watch_parent, initargs=(os.getpid(),))
