"""`python -m server.admin`: prune removes old results' PNGs and keeps their scores, usage
counts the data directory by kind; and a pruned result still reads as «done», on the API
and on the exercise page (its scores, and a note instead of the images)."""

from __future__ import annotations

import json
import os
import sqlite3
import subprocess
import sys
import time
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path, PurePath

import numpy as np
import pytest
from fastapi.testclient import TestClient

from server.admin import main, open_database
from server.app import create_app
from server.grading.queue import QUEUE_VARIABLE
from server.records import submission_store as store
from server.records.database import SQLITE_FILE, create_database_engine
from server.records.retention import KINDS, Tally, kind_of, prune, usage
from server.records.storage import DATA_VARIABLE
from server.records.tables import gradings
from server.site.i18n import translate
from server.site.paths import ROOT
from server.site.png import encode_png
from tests.exercises.test_exercise_page import SIZE, wait_ready

DAY = 86400.0
OLD = "a" * 32  # graded 40 days ago
OLD_BY_MTIME = "b" * 32  # no "graded" time: its file is 60 days old
RECENT = "c" * 32  # graded yesterday
FAILED = "d" * 32  # an «error» result of 40 days ago: it never had images
QUEUED = "e" * 32  # a submission without a result
CONFIGS = 3
IMAGE_KINDS = ("image", "reference", "heatmap")
EXERCISE = "transparency-alpha"
# The fixture's submissions are anonymous and 61 days old: kept by the anonymous prune
# (tests/classroom/test_class_safety.py tests it) while these tests look at the images' prune.
KEEP_ANONYMOUS = {"REALISMO_ANONYMOUS_DAYS": "365"}


@dataclass
class FakeData:
    """A data directory as the server leaves it, and what each kind of file in it adds up to."""

    path: Path
    expected: dict[str, Tally] = field(default_factory=lambda: {kind: Tally() for kind in KINDS})
    pngs: dict[str, Tally] = field(default_factory=dict)  # per result

    def put(self, relative: str, data: bytes, kind: str) -> Path:
        path = self.path / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
        self.expected[kind].add(len(data))
        return path

    def files(self) -> dict[str, bytes]:
        return {str(path.relative_to(self.path)): path.read_bytes() for path in self.path.rglob("*") if path.is_file()}


def _png(rng: np.random.Generator, width: int, height: int) -> bytes:
    return encode_png(rng.integers(0, 256, (height, width, 4), dtype=np.uint8))


def _summary(status: str, score: int) -> dict:
    """Shaped like GradeResult.summary(); an «error» result has no configurations."""
    configs = [{"params": {"alpha": 0.3 + 0.1 * i}, "flip": 0.001 * (i + 1), "score": score}
               for i in range(CONFIGS if status == "graded" else 0)]
    return {"status": status, "score": score, "passed": score >= 50, "log": "", "configs": configs}


@pytest.fixture
def data(tmp_path) -> FakeData:
    fake = FakeData(tmp_path / "data")
    rng = np.random.default_rng(7)
    now = time.time()
    results = {OLD: (40, 80), OLD_BY_MTIME: (60, 30), RECENT: (1, 100), FAILED: (40, 0)}
    for submission_id in [*results, QUEUED]:
        record = {"id": submission_id, "exercise": EXERCISE, "source": "#version 300 es\nvoid main() {}\n",
                  "submitted": datetime.fromtimestamp(now - 61 * DAY, timezone.utc).isoformat()}
        fake.put(f"submissions/{submission_id}.json", json.dumps(record).encode(), "submissions")
    for submission_id, (days, score) in results.items():
        graded = submission_id != FAILED
        images = [{kind: f"/api/submissions/{submission_id}/{kind}/{i}.png" for kind in IMAGE_KINDS}
                  for i in range(CONFIGS if graded else 0)]
        record = {"id": submission_id, "graded": datetime.fromtimestamp(now - days * DAY, timezone.utc).isoformat(),
                  "seconds": 1.4, "result": _summary("graded" if graded else "error", score), "images": images}
        if submission_id == OLD_BY_MTIME:
            del record["graded"]
        path = fake.put(f"results/{submission_id}.json", json.dumps(record).encode(), "results")
        os.utime(path, (now - days * DAY, now - days * DAY))
        fake.pngs[submission_id] = Tally()
        for i in range(len(images)):
            for kind in IMAGE_KINDS:
                png = _png(rng, 24 + i, 16)
                fake.put(f"results/{submission_id}/{kind}-{i}.png", png, "result-images")
                fake.pngs[submission_id].add(len(png))
    for i in range(CONFIGS):
        fake.put(f"exercise-references/{EXERCISE}/{'f' * 64}-{i}.png", _png(rng, 24, 16), "exercise-references")
    fake.put(f"ssao-reference/{'0' * 64}.png", _png(rng, 32, 32), "ssao-reference")
    fake.put(f"ssao-reference/{'0' * 64}.json", b'{"seconds": 0.5}', "ssao-reference")
    fake.put("server-8123.log", b"INFO: started\n", "other")
    queue = fake.path / "grading.sqlite3"  # a real database: the route test's server opens it
    with sqlite3.connect(queue) as database:
        database.execute("CREATE TABLE fixture (key TEXT)")
    database.close()
    fake.expected["queue"].add(queue.stat().st_size)
    # A data directory from before the database: its first start imports the files (migration 0003).
    open_database(fake.path).dispose()
    fake.expected["database"].add((fake.path / SQLITE_FILE).stat().st_size)
    return fake


def _record(data: FakeData, grading_id: str) -> store.Grading:
    database = create_database_engine(f"sqlite:///{data.path / SQLITE_FILE}")
    try:
        return store.latest_grading(database, grading_id)
    finally:
        database.dispose()


def test_prune_removes_the_old_results_images_and_keeps_their_scores(data):
    before = data.files()
    removed = prune(data.path, 30)

    assert removed == {OLD: data.pngs[OLD], OLD_BY_MTIME: data.pngs[OLD_BY_MTIME]}
    assert removed[OLD].files == CONFIGS * 3 and removed[OLD].bytes > 0
    for submission_id in (OLD, OLD_BY_MTIME):
        assert not (data.path / "results" / submission_id).exists()
        record = _record(data, submission_id)
        old = json.loads(before[f"results/{submission_id}.json"])
        assert record.images == 0 and record.pruned_at.tzinfo is not None
        assert record.summary() == old["result"]  # score, status, log and per-configuration FLIP
    after = data.files()
    untouched = {name: content for name, content in before.items()
                 if not (name.startswith(f"results/{OLD}/") or name.startswith(f"results/{OLD_BY_MTIME}/")
                         or name.startswith(SQLITE_FILE))}
    assert {name: after[name] for name in untouched} == untouched  # the recent one, the submissions, the rest
    assert len([name for name in after if name.startswith(f"results/{RECENT}/")]) == CONFIGS * 3

    assert prune(data.path, 30) == {}  # nothing left to do


def test_a_dry_run_deletes_nothing_and_says_what_a_prune_would(data):
    before = data.files()
    would = prune(data.path, 30, dry_run=True)
    assert data.files() == before
    assert would == prune(data.path, 30)


def test_a_prune_stopped_after_the_row_ends_at_the_next(data):
    """The row is changed before the PNGs go: PNGs left behind are still found."""
    database = create_database_engine(f"sqlite:///{data.path / SQLITE_FILE}")
    pruned_at = datetime(2000, 1, 1, tzinfo=timezone.utc)
    with database.begin() as connection:
        connection.execute(gradings.update().where(gradings.c.id == OLD).values(images=0, pruned_at=pruned_at))
    database.dispose()
    record = _record(data, OLD)
    assert prune(data.path, 30)[OLD] == data.pngs[OLD]
    assert not (data.path / "results" / OLD).exists() and _record(data, OLD) == record


def test_usage_counts_each_kind(data):
    assert usage(data.path) == data.expected
    assert usage(data.path / "missing") == {kind: Tally() for kind in KINDS}


@pytest.mark.parametrize("relative, kind", [
    ("submissions/x.json", "submissions"), ("results/x.json", "results"), ("results/x/image-0.png", "result-images"),
    ("grading.sqlite3", "queue"), ("grading.sqlite3-wal", "queue"), ("realismo.sqlite3", "database"),
    ("realismo.sqlite3-wal", "database"), ("exercise-references/e/k-0.png", "exercise-references"),
    ("ssao-reference/k.png", "ssao-reference"), ("server-1.log", "other"), ("x/grading.sqlite3", "other"),
])
def test_kind_of(relative, kind):
    assert kind_of(PurePath(relative)) == kind


def _run(data: Path, *arguments: str) -> subprocess.CompletedProcess:
    env = {**os.environ, DATA_VARIABLE: str(data), **KEEP_ANONYMOUS}
    return subprocess.run([sys.executable, "-m", "server.admin", *arguments], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=60)


def _usage_bytes(stdout: str) -> dict[str, int]:
    """The bytes column of `usage`'s table, by label."""
    labels = [*KINDS.values(), "total"]
    return {label: int(line.split()[-1]) for line in stdout.splitlines() for label in labels
            if line.strip().startswith(label + " ")}


def test_the_commands(data):
    old_pngs = data.pngs[OLD].files + data.pngs[OLD_BY_MTIME].files
    old_bytes = data.pngs[OLD].bytes + data.pngs[OLD_BY_MTIME].bytes

    before = data.files()
    dry = _run(data.path, "prune", "--older-than", "30", "--dry-run")
    assert dry.returncode == 0, dry.stderr
    assert OLD in dry.stdout and OLD_BY_MTIME in dry.stdout and RECENT not in dry.stdout
    assert f"Would remove: {old_pngs} PNG, 2 resultados / results" in dry.stdout and f"({old_bytes} bytes)" in dry.stdout
    assert data.files() == before

    shown = _run(data.path, "usage")
    assert shown.returncode == 0, shown.stderr
    sizes = {KINDS[kind]: tally.bytes for kind, tally in data.expected.items()}
    assert _usage_bytes(shown.stdout) == {**sizes, "total": sum(sizes.values())}

    pruned = _run(data.path, "prune", "--older-than", "30")
    assert pruned.returncode == 0, pruned.stderr
    assert f"Removed: {old_pngs} PNG" in pruned.stdout and f"({old_bytes} bytes)" in pruned.stdout
    assert not (data.path / "results" / OLD).exists() and _record(data, OLD).score == 80
    after = _usage_bytes(_run(data.path, "usage").stdout)
    assert after[KINDS["result-images"]] == data.pngs[RECENT].bytes

    missing = _run(data.path / "missing", "usage")
    assert missing.returncode == 0 and "does not exist" in missing.stdout, missing.stderr
    assert _usage_bytes(missing.stdout)["total"] == 0

    kept = data.files()
    refused = _run(data.path, "prune", "--older-than", "-3")
    assert refused.returncode == 2 and "--older-than" in refused.stderr and "'-3'" in refused.stderr
    assert data.files() == kept


@pytest.mark.parametrize("arguments, message", [
    (["prune", "--older-than", "abc"], "must be a number of days"),
    (["prune", "--older-than", "-0.5"], "must be a number of days"),
    (["prune", "--older-than", "inf"], "must be a number of days"),
    ([], "required"),
    (["vacuum"], "invalid choice"),
])
def test_bad_arguments_exit_non_zero_with_a_message(arguments, message, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(arguments)
    assert exit_.value.code == 2 and message in capsys.readouterr().err


def test_a_pruned_result_is_still_done_on_the_api(data, monkeypatch):
    monkeypatch.setenv(DATA_VARIABLE, str(data.path))
    for name, value in KEEP_ANONYMOUS.items():
        monkeypatch.setenv(name, value)
    monkeypatch.delenv(QUEUE_VARIABLE, raising=False)
    prune(data.path, 30)
    with TestClient(create_app()) as client:
        answer = client.get(f"/api/submissions/{OLD}").json()
        assert answer["status"] == "done" and answer["images"] == [] and answer["result"]["score"] == 80
        assert [config["flip"] for config in answer["result"]["configs"]] == [0.001, 0.002, 0.003]
        assert client.get(f"/api/submissions/{OLD}/image/0.png").status_code == 404
        assert len(client.get(f"/api/submissions/{RECENT}").json()["images"]) == CONFIGS
        assert client.get(f"/api/submissions/{RECENT}/heatmap/2.png").status_code == 200


def test_the_page_shows_a_pruned_results_scores_and_says_the_images_are_gone(browser_context, server_url):
    """showResult in web/js/exercise.js, given what the API answers for a pruned result."""
    page = browser_context.new_page()
    problems: list[str] = []
    page.on("pageerror", lambda error: problems.append(str(error)))
    done = {"id": OLD, "status": "done", "result": _summary("graded", 80), "images": []}
    page.route(f"**/api/exercises/{EXERCISE}/submissions",
               lambda route: route.fulfill(status=202, json={"id": OLD, "status": "queued", "position": 0}))
    page.route(f"**/api/submissions/{OLD}", lambda route: route.fulfill(json=done))
    try:
        page.goto(f"{server_url}/exercises/{EXERCISE}?{SIZE}")
        wait_ready(page)
        page.locator("#exercise-submit").click()
        page.wait_for_function("() => document.querySelectorAll('#exercise-result figure').length > 0", timeout=30_000)
        assert page.locator("#exercise-submit-status").inner_text().startswith("Nota: 80 / 100")
        figures = page.locator("#exercise-result figure")
        assert figures.count() == CONFIGS and page.locator("#exercise-result img").count() == 0
        for i in range(CONFIGS):
            text = figures.nth(i).inner_text()
            assert f"Configuración {i + 1}: 80 / 100" in text and translate("exercise.submit.pruned", "es") in text
        assert problems == []
    finally:
        page.close()
