"""The submissions and gradings in the database (server/records/submission_store.py), on SQLite and
PostgreSQL; and the migration that imports what a data directory kept as files before it."""

from __future__ import annotations

import json
from datetime import datetime, timedelta, timezone
from pathlib import Path

import numpy as np
from fastapi.testclient import TestClient

from server.app import create_app
from server.grading.queue import QUEUE_VARIABLE
from server.records import submission_store as store
from server.records.database import SQLITE_FILE, create_database_engine, migrate
from server.records.storage import DATA_VARIABLE
from server.site.png import encode_png
from tests.records.test_database import engine, postgres_url  # noqa: F401 (fixtures: both engines)

T0 = datetime(2026, 12, 1, 9, 0, tzinfo=timezone.utc)


def _submission(submission_id: str, sequence: int, **changes) -> store.Submission:
    fields = dict(id=submission_id, exercise_id="transparency-alpha", student_id=None, client="address:local",
                  source="void main() {}", submitted_at=T0 + timedelta(minutes=sequence), sequence=sequence,
                  late=False, penalty_percent=0)
    return store.Submission(**{**fields, **changes})


def _grading(grading_id: str, submission_id: str, score: int, minutes: int, regrade_id: int | None = None):
    return store.Grading(grading_id, submission_id, regrade_id, T0 + timedelta(minutes=minutes), 0.5, "graded", score,
                         score >= 80, None, [{"flip": 0.01, "score": score}], 3, None)


def test_a_grading_is_stored_once_and_the_newest_is_the_result(engine):
    migrate(engine)
    store.add_submission(engine, _submission("a" * 32, 1))
    store.add_submission(engine, _submission("b" * 32, 2))
    assert [s.id for s in store.ungraded(engine)] == ["a" * 32, "b" * 32]
    assert store.add_grading(engine, _grading("a" * 32, "a" * 32, 40, 5))
    assert not store.add_grading(engine, _grading("a" * 32, "a" * 32, 90, 6))  # collected twice: the first stays
    assert [s.id for s in store.ungraded(engine)] == ["b" * 32]
    assert store.latest_grading(engine, "a" * 32).score == 40
    with engine.begin() as connection:
        regrade = connection.execute(store.regrades.insert().values(
            exercise_id="transparency-alpha", requested_at=T0, total=1)).inserted_primary_key[0]
    again = store.regrading_id("a" * 32, regrade)
    assert again == store.regrading_id("a" * 32, regrade) and len(again) == 32 and again != "a" * 32
    assert store.add_grading(engine, _grading(again, "a" * 32, 95, 60, regrade))
    assert store.latest_grading(engine, "a" * 32).score == 95
    assert [g.score for g in store.history(engine, "a" * 32)] == [40, 95]
    found = store.find_submission(engine, "a" * 32)
    assert found == _submission("a" * 32, 1) and found.submitted_at.tzinfo is not None
    assert store.find_submission(engine, "c" * 32) is None


def _old_data_directory(data: Path) -> dict[str, str]:
    """What a server before the database left: one graded submission with its PNGs, one
    pruned, one never graded, and a file that is not JSON."""
    ids = {"graded": "1" * 32, "pruned": "2" * 32, "queued": "3" * 32}
    (data / "submissions").mkdir(parents=True)
    (data / "results").mkdir()
    for sequence, (kind, sid) in enumerate(ids.items(), 1):
        record = {"id": sid, "exercise": "transparency-alpha", "source": f"// {kind}", "client": f"client:{sid}",
                  "submitted": f"2026-11-0{sequence}T10:00:00.000+00:00", "sequence": sequence}
        (data / "submissions" / f"{sid}.json").write_text(json.dumps(record))
    images = [{kind: f"/api/submissions/{ids['graded']}/{kind}/0.png" for kind in ("image", "reference", "heatmap")}]
    summary = {"status": "graded", "score": 72, "passed": False, "log": None, "configs": [{"flip": 0.2, "score": 72}]}
    (data / "results" / f"{ids['graded']}.json").write_text(json.dumps(
        {"id": ids["graded"], "graded": "2026-11-01T10:00:05+00:00", "seconds": 0.7, "result": summary,
         "images": images}))
    (data / "results" / f"{ids['pruned']}.json").write_text(json.dumps(
        {"id": ids["pruned"], "graded": "2026-11-02T10:00:05+00:00", "seconds": 0.7, "images": [],
         "pruned": "2026-12-01T00:00:00+00:00", "result": {**summary, "score": 100, "passed": True}}))
    (data / "results" / ids["graded"]).mkdir()
    png = encode_png(np.full((4, 4, 4), 200, np.uint8))
    for kind in ("image", "reference", "heatmap"):
        (data / "results" / ids["graded"] / f"{kind}-0.png").write_bytes(png)
    (data / "submissions" / "broken.json").write_text("{not json")
    return ids


def test_a_data_directory_from_before_the_database_keeps_its_submissions_and_results(tmp_path, monkeypatch):
    ids = _old_data_directory(tmp_path)
    monkeypatch.setenv(DATA_VARIABLE, str(tmp_path))
    monkeypatch.delenv(QUEUE_VARIABLE, raising=False)
    # The server starts the day after the old one's last submission: none is old enough to prune.
    the_next_day = datetime(2026, 11, 4, 12, tzinfo=timezone.utc)
    with TestClient(create_app(database_url=f"sqlite:///{tmp_path / SQLITE_FILE}", clock=lambda: the_next_day)) as client:
        graded = client.get(f"/api/submissions/{ids['graded']}").json()
        assert graded["status"] == "done" and graded["result"]["score"] == 72
        assert graded["images"][0]["heatmap"] == f"/api/submissions/{ids['graded']}/heatmap/0.png"
        png = client.get(graded["images"][0]["heatmap"])
        assert png.status_code == 200 and png.content == (tmp_path / "results" / ids["graded"] / "heatmap-0.png").read_bytes()
        pruned = client.get(f"/api/submissions/{ids['pruned']}").json()
        assert pruned["status"] == "done" and pruned["result"]["score"] == 100 and pruned["images"] == []
        # Never graded: back in the queue (no grader here, so it waits there).
        assert client.get(f"/api/submissions/{ids['queued']}").json()["status"] == "queued"
    database = create_database_engine(f"sqlite:///{tmp_path / SQLITE_FILE}")
    submitted = store.find_submission(database, ids["queued"])
    assert (submitted.source, submitted.client, submitted.sequence) == ("// queued", f"client:{ids['queued']}", 3)
    assert submitted.submitted_at == datetime(2026, 11, 3, 10, tzinfo=timezone.utc)
    assert store.latest_grading(database, ids["pruned"]).pruned_at == datetime(2026, 12, 1, tzinfo=timezone.utc)
    migrate(database, tmp_path)  # the next start: imported once, not again
    assert len(store.history(database, ids["graded"])) == 1
