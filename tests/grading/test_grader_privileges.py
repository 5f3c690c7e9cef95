"""The grader's browser runs without root and cannot read the solutions: every process
of a grader's Chromium (server/grading/browser.py, launched unprivileged) has uids and gids other
than 0, and that user cannot open a solution file (server/exercises/exercise.py makes them private)."""

from __future__ import annotations

import errno
import os
import shutil
import tempfile
from pathlib import Path

import pytest

from server.exercises.exercise import EXERCISES_DIR, load_exercises
from server.grading.grade import grade
from server.grading.queue import GradingQueue
from server.grading.renderer import Renderer, _process_tree
from server.records.database import SQLITE_FILE, create_database_engine, migrate
from server.site.paths import WEB_DIR

EXERCISES = load_exercises()
EXERCISE = EXERCISES["transparency-alpha"]
PUBLIC_FILE = WEB_DIR / "shaders" / "phong.frag"  # served to everyone: the user must be able to open it


def process(pid: int) -> tuple[bytes, list[int], list[int]] | None:
    """Its command line, its real, effective, saved and filesystem uids, and the same of its gids
    (/proc/<pid>/status); None if it has exited since."""
    try:
        command = Path(f"/proc/{pid}/cmdline").read_bytes()
        status = dict(line.split(":", 1) for line in Path(f"/proc/{pid}/status").read_text().splitlines())
    except (FileNotFoundError, ProcessLookupError):
        return None
    return command, [int(uid) for uid in status["Uid"].split()], [int(gid) for gid in status["Gid"].split()]


def open_as(uid: int, gid: int, path: Path) -> int:
    """The errno of open(path) in a child process running as uid:gid with no other groups, 0 if it
    opened. A fork, not a new interpreter: this one may live where that user cannot go (/root/.pyenv)."""
    pid = os.fork()
    if pid == 0:  # the child: nothing may escape into pytest's code, so it always leaves by _exit
        code = 255
        try:
            os.setgroups([])
            os.setgid(gid)
            os.setuid(uid)
            with open(path, "rb"):
                code = 0
        except OSError as error:
            code = error.errno
        finally:
            os._exit(code)
    return os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1])


def test_loading_makes_the_solution_and_its_folder_private(tmp_path):
    folder = tmp_path / EXERCISE.id
    shutil.copytree(EXERCISES_DIR / EXERCISE.id, folder)
    folder.chmod(0o755)
    (folder / EXERCISE.solution.name).chmod(0o644)  # as a checkout gives them
    exercise = load_exercises(tmp_path)[EXERCISE.id]
    assert oct(exercise.folder.stat().st_mode & 0o777) == oct(0o700)
    assert oct(exercise.solution.stat().st_mode & 0o777) == oct(0o600)


@pytest.mark.skipif(os.geteuid() != 0, reason="only root can run the browser as another user and check that user")
def test_the_grader_browser_runs_without_root_and_cannot_read_the_solutions(server_url, playwright):
    renderer = Renderer(server_url, playwright=playwright)
    try:
        # A render, so the browser has its renderer and GPU processes, and right (the sandbox breaks nothing).
        assert grade(renderer, EXERCISE, EXERCISE.solution_source(), "a-submission").score == 100
        tree = {pid: process(pid) for pid in _process_tree(renderer._marker)}
    finally:
        renderer.close()
    processes = [found for found in tree.values() if found is not None]
    assert any(b"--type=gpu-process" in command for command, _, _ in processes)
    assert any(b"--type=renderer" in command for command, _, _ in processes)
    assert all(0 not in uids and 0 not in gids for _, uids, gids in processes), tree
    users = {(uids[0], gids[0]) for _, uids, gids in processes}
    assert len(users) == 1, users
    (uid, gid), = users
    assert open_as(uid, gid, PUBLIC_FILE) == 0
    for exercise in EXERCISES.values():
        assert open_as(uid, gid, exercise.solution) == errno.EACCES, exercise.solution
    # Nor other students' submissions: the queue makes its data directory private. (Not in
    # pytest's tmp_path, which the user cannot enter anyway: in a folder open to all.)
    base = Path(tempfile.mkdtemp())
    try:
        base.chmod(0o755)
        data = base / "data"
        data.mkdir()
        (data / "before.json").write_text("{}")
        assert open_as(uid, gid, data / "before.json") == 0  # what the queue changes: this
        database = create_database_engine(f"sqlite:///{data / SQLITE_FILE}")
        migrate(database, data)
        queue = GradingQueue(EXERCISES, database, data=data, url="")
        queue.submit(EXERCISE, "// another student's code")
        assert open_as(uid, gid, data / SQLITE_FILE) == errno.EACCES
        assert open_as(uid, gid, data / "before.json") == errno.EACCES
    finally:
        shutil.rmtree(base)
