"""`python -m server` in a process of its own, with its graders, exactly as deployed; and
`python -m server.grading.grader` beside it. (The site in a thread of this process: server/local_site.py.)"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import urllib.request
import uuid
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from server.grading.queue import QUEUE_VARIABLE
from server.local_site import free_port
from server.records.storage import DATA_VARIABLE


@contextmanager
def _spawned(module: str, arguments: list[str], data: Path, log_path: Path,
             env: dict[str, str] | None = None) -> Iterator[subprocess.Popen]:
    """`python -m module` with REALISMO_DATA=`data` and the SQLite queue, and `env` on top, its
    output in `log_path`. Its own session, so that after a SIGKILL the browsers it started go
    too (by its process group)."""
    inherited = {key: value for key, value in os.environ.items() if key != QUEUE_VARIABLE}
    with open(log_path, "wb") as log:
        process = subprocess.Popen(
            [sys.executable, "-m", module, *arguments], cwd=Path(__file__).resolve().parent.parent,
            env={**inherited, DATA_VARIABLE: str(data), **(env or {})}, stdout=log, stderr=subprocess.STDOUT,
            start_new_session=True,
        )
    try:
        yield process
    finally:
        if process.poll() is None:
            process.send_signal(signal.SIGINT)
            try:
                process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                process.kill()
        try:
            os.killpg(process.pid, signal.SIGKILL)  # what a killed process leaves: its Playwright driver, Chromium
        except ProcessLookupError:
            pass
        process.wait()


@contextmanager
def server_process(data: Path, graders: int, start_seconds: float = 30,
                   env: dict[str, str] | None = None) -> Iterator[tuple[str, subprocess.Popen]]:
    """`python -m server --graders N` on a free port, ready to answer, with `env` added to its
    environment (a session key, the queue's limits); its log in `data`."""
    port = free_port()
    url = f"http://127.0.0.1:{port}"
    log_path = data / f"server-{port}.log"
    arguments = ["--port", str(port), "--graders", str(graders)]
    with _spawned("server", arguments, data, log_path, env) as process:
        deadline = time.monotonic() + start_seconds
        while not _answers(f"{url}/healthz"):
            if process.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"python -m server did not start:\n{log_path.read_text()}")
            time.sleep(0.1)
        yield url, process


@contextmanager
def grader_process(site_url: str, data: Path, workers: int) -> Iterator[subprocess.Popen]:
    """`python -m server.grading.grader`: extra graders for the server at `site_url`; its log in `data`."""
    arguments = ["--site", site_url, "--workers", str(workers)]
    with _spawned("server.grading.grader", arguments, data, data / f"grader-{uuid.uuid4().hex[:8]}.log") as process:
        yield process


def _answers(url: str) -> bool:
    try:
        with urllib.request.urlopen(url, timeout=1) as response:
            return response.status == 200
    except OSError:
        return False
