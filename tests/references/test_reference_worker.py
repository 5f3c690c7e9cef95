"""What the server starts ends with it, even when it is killed by SIGKILL: the SSAO
reference's worker process and its resource tracker, the graders' Playwright driver and
their Chromium."""

from __future__ import annotations

import os
import signal
import time
import urllib.request
from pathlib import Path
from urllib.parse import urlencode

import httpx2

from server.exercises.exercise import load_exercises
from server.references.ray_scene import DEFAULT_CAMERA, orbit_camera
from tools.live_server import server_process

# The worker imports numpy before its first job: allow for a slow, busy machine.
DEADLINE = 120
END_DEADLINE = 30  # the worker looks for its parent twice a second; the tracker ends with it


def numbers(values) -> str:
    return ",".join(repr(float(value)) for value in values)


def _stat(pid: int) -> list[str] | None:
    """/proc/<pid>/stat after the command name (state, parent, …); None once the process is gone."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None


def alive(pid: int) -> bool:
    stat = _stat(pid)
    return stat is not None and stat[0] != "Z"  # a zombie has ended: only its adopter's wait is missing


def children(parent: int) -> dict[int, str]:
    found = {}
    for entry in Path("/proc").iterdir():
        stat = _stat(int(entry.name)) if entry.name.isdigit() else None
        if stat is not None and int(stat[1]) == parent:
            try:
                found[int(entry.name)] = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
            except OSError:  # it ended meanwhile
                pass
    return found


def descendants(root: int) -> dict[int, str]:
    found, parents = {}, [root]
    while parents:
        grown = {pid: command for parent in parents for pid, command in children(parent).items()}
        found |= grown
        parents = list(grown)
    return found


def wait_for(condition, what, seconds: float = DEADLINE) -> None:
    """Until condition() holds; `what` (a text, or a function giving it) says what did not happen."""
    deadline = time.monotonic() + seconds
    while not condition():
        assert time.monotonic() < deadline, what() if callable(what) else what
        time.sleep(0.1)


def kill_and_wait(server, processes: dict[int, str]) -> None:
    """SIGKILL for the server alone, then until every one of `processes` has ended by itself
    (inside server_process's block, which would kill the whole process group on leaving)."""
    os.kill(server.pid, signal.SIGKILL)
    server.wait()
    def left() -> dict[int, str]:
        return {pid: command for pid, command in processes.items() if alive(pid)}

    wait_for(lambda: not left(), lambda: f"still running after the server was killed: {left()}", END_DEADLINE)


def test_the_graders_browsers_end_with_a_killed_server(tmp_path):
    exercise = load_exercises()["transparency-alpha"]
    with server_process(tmp_path, graders=1) as (url, server):
        submitted = httpx2.post(f"{url}/api/exercises/{exercise.id}/submissions",
                                json={"source": exercise.solution_source()}, timeout=10).json()
        status = f"{url}/api/submissions/{submitted['id']}"
        wait_for(lambda: httpx2.get(status, timeout=10).json()["status"] == "done", "not graded in time")
        started = descendants(server.pid)
        assert any("run-driver" in command for command in started.values()), started
        assert any("--realismo-grader=" in command for command in started.values()), started
        kill_and_wait(server, started)


def test_the_worker_and_the_resource_tracker_end_with_a_killed_server(tmp_path):
    view, projection = orbit_camera(**DEFAULT_CAMERA, aspect=1.0)
    query = urlencode({"view": numbers(view), "projection": numbers(projection), "width": 16, "height": 16,
                       "radius": 0.5})
    with server_process(tmp_path, graders=0) as (url, server):
        # Until the job is done: the worker is then idle, waiting for the next one, as a
        # server killed between two requests leaves it.
        reference = f"{url}/api/ssao/reference?{query}"
        wait_for(lambda: urllib.request.urlopen(reference).status == 200, "the reference was not computed in time")
        spawned = children(server.pid)
        assert any("spawn_main" in command for command in spawned.values()), spawned
        assert any("resource_tracker" in command for command in spawned.values()), spawned
        kill_and_wait(server, spawned)
