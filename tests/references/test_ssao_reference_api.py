"""The routes of the SSAO reference: validation, the job in its own process, the disk cache."""

from __future__ import annotations

import os
import re
import time
from concurrent.futures import Executor, Future

import numpy as np
import pytest
from fastapi.testclient import TestClient

import server.records.storage as storage
import server.references.jobs as reference_jobs
from server.app import create_app
from server.references.ambient_occlusion import RAYS, load_scene, primary_hits
from server.references.kinds import OcclusionRequest
from server.references.ray_scene import DEFAULT_CAMERA, orbit_camera
from server.site.png import decode_png

WIDTH, HEIGHT = 64, 48
# The spawned worker imports numpy first: allow for a slow, busy machine.
DEADLINE = 120


def numbers(values) -> str:
    return ",".join(repr(float(value)) for value in values)


VIEW, PROJECTION = orbit_camera(**DEFAULT_CAMERA, aspect=WIDTH / HEIGHT)
GOOD = {"view": numbers(VIEW), "projection": numbers(PROJECTION), "width": WIDTH, "height": HEIGHT, "radius": 0.5}


@pytest.fixture
def client(tmp_path, monkeypatch):
    """A fresh app (its own worker) and an empty cache: no test depends on an old entry."""
    monkeypatch.setenv(storage.DATA_VARIABLE, str(tmp_path))
    with TestClient(create_app(), raise_server_exceptions=False) as test_client:
        yield test_client


def wait_until_done(client: TestClient, params: dict, route: str = "/api/ssao/reference") -> dict:
    deadline = time.monotonic() + DEADLINE
    while True:
        response = client.get(route, params=params)
        body = response.json()
        assert body["status"] != "failed", body
        if body["status"] == "done":
            assert response.status_code == 200
            return body
        assert response.status_code == 202 and 0 <= body["progress"] <= 1
        assert time.monotonic() < deadline, "the reference was not computed in time"
        time.sleep(0.1)


@pytest.mark.parametrize(
    "change, parameter",
    [
        ({"view": None}, "view"),
        ({"projection": None}, "projection"),
        ({"view": ""}, "view"),
        ({"view": numbers(VIEW[:15])}, "view"),
        ({"view": numbers(VIEW) + ","}, "view"),
        ({"projection": numbers(PROJECTION) + ",1"}, "projection"),
        ({"view": numbers(VIEW).replace("1.0", "nan", 1)}, "view"),
        ({"view": "a" + numbers(VIEW)[1:]}, "view"),
        ({"view": numbers(VIEW).replace(",", ", ")}, "view"),
        ({"projection": numbers(PROJECTION[:15]) + ",inf"}, "projection"),
        ({"projection": numbers(PROJECTION[:15]) + ",1e999"}, "projection"),  # matches the pattern, infinite as a float
        ({"width": 0}, "width"),
        ({"width": 5000}, "width"),
        ({"width": "sixty"}, "width"),
        ({"width": "inf"}, "width"),
        ({"height": 15}, "height"),
        ({"height": "12.5"}, "height"),
        ({"width": None}, "width"),
        ({"height": None}, "height"),
        ({"radius": 9}, "radius"),
        ({"radius": 0.01}, "radius"),
        ({"radius": "NaN"}, "radius"),
        ({"radius": "inf"}, "radius"),
        ({"radius": "-inf"}, "radius"),
        ({"radius": "half"}, "radius"),
        ({"radius": None}, "radius"),
        ({"view": numbers([0] * 16)}, "view"),
        ({"projection": numbers([1, 0, 0, 0] * 4)}, "projection"),
        ({"view": numbers([1e300] * 16)}, "view"),
    ],
)
def test_bad_parameters_are_422_naming_the_parameter(client, change, parameter):
    """One sentence that names the parameter and says what it must be: the page shows it."""
    params = {name: value for name, value in {**GOOD, **change}.items() if value is not None}
    assert_names(client.get("/api/ssao/reference", params=params), parameter)


def assert_names(response, parameter: str) -> None:
    """A 422 whose detail is one sentence that starts with the parameter's name."""
    assert response.status_code == 422
    detail = response.json()["detail"]
    assert isinstance(detail, str) and detail.startswith(f"{parameter} "), response.json()
    said = detail.removeprefix(f"{parameter} ")
    assert said.startswith(("is required: ", "must be ")) or said == "is not an invertible matrix", detail


def test_every_bad_parameter_is_named_at_once(client):
    params = {**GOOD, "width": 0, "radius": "NaN"}
    del params["view"]
    detail = client.get("/api/ssao/reference", params=params).json()["detail"]
    assert detail.split("; ") == [
        "view is required: 16 comma-separated finite numbers, column-major as gl-matrix stores them",
        "width must be an integer from 16 to 512, in pixels",
        "radius must be a number from 0.05 to 2.0",
    ]


def test_the_openapi_page_documents_each_parameter_with_its_type_and_bounds(client):
    operation = client.get("/api/openapi.json").json()["paths"]["/api/ssao/reference"]["get"]
    parameters = {parameter["name"]: parameter for parameter in operation["parameters"]}
    assert set(parameters) == {"view", "projection", "width", "height", "radius"}
    assert all(parameter["in"] == "query" and parameter["required"] for parameter in parameters.values())
    assert all(parameter["description"] for parameter in parameters.values())
    for name, camera in (("view", VIEW), ("projection", PROJECTION)):
        schema = parameters[name]["schema"]
        assert schema["type"] == "string"
        assert re.fullmatch(schema["pattern"], numbers(camera))
        assert not re.fullmatch(schema["pattern"], numbers(camera[:15]))
        assert not re.fullmatch(schema["pattern"], numbers(camera) + ",1")
    for name in ("width", "height"):
        schema = parameters[name]["schema"]
        assert (schema["type"], schema["minimum"], schema["maximum"]) == ("integer", 16, 512)
    schema = parameters["radius"]["schema"]
    assert (schema["type"], schema["minimum"], schema["maximum"]) == ("number", 0.05, 2.0)


def as_the_page_prints(values) -> str:
    """web/js/lessons/ssao.js's numbers(): each rounded to 6 decimals, as JavaScript prints a Number."""
    printed = (f"{round(value, 6):.6f}".rstrip("0").rstrip(".") for value in values)
    return ",".join("0" if text == "-0" else text for text in printed)


def test_the_pages_format_is_accepted(client):
    """The URL the page builds: its integers printed without a point."""
    page = {"view": as_the_page_prints(VIEW), "projection": as_the_page_prints(PROJECTION),
            "width": "16", "height": "16", "radius": "0.5"}
    assert ",0," in page["view"] and page["view"].endswith(",1")
    response = client.get("/api/ssao/reference", params=page)
    assert response.status_code in (200, 202), response.json()


@pytest.mark.parametrize(
    "name",
    ["0" * 64, "f" * 63, "A" * 64, "0" * 65, "..", "%2E%2E%2F%2E%2E%2Fpyproject.toml%00", "x" * 64],
)
def test_unknown_or_malformed_keys_are_404(client, name):
    response = client.get(f"/api/ssao/reference/{name}.png")
    assert response.status_code == 404
    assert response.headers["content-type"].startswith("application/json")


def test_an_uncached_reference_is_computed_aside_then_served_from_the_cache(client, tmp_path):
    first = client.get("/api/ssao/reference", params=GOOD)
    assert first.status_code == 202
    body = first.json()
    assert body["status"] in ("queued", "computing") and 0 <= body["progress"] <= 1
    assert (body["width"], body["height"], body["radius"], body["rays"]) == (WIDTH, HEIGHT, 0.5, RAYS)
    assert len(body["key"]) == 64

    # The computation runs in another process: other requests go on (how fast, the benchmark says).
    assert client.get("/healthz").status_code == 200

    done = wait_until_done(client, GOOD)
    assert done["key"] == body["key"] and done["image"] == f"/api/ssao/reference/{body['key']}.png"
    assert done["seconds"] > 0
    image = client.get(done["image"])
    assert image.status_code == 200 and image.headers["content-type"] == "image/png"
    assert "immutable" in image.headers["cache-control"]
    pixels = decode_png(image.content)
    assert pixels.shape == (HEIGHT, WIDTH, 4)
    background = (primary_hits(load_scene(), VIEW, PROJECTION, WIDTH, HEIGHT).objects < 0).reshape(HEIGHT, WIDTH)
    assert np.array_equal(pixels[..., 3] == 0, background) and np.all(pixels[~background, 3] == 255)
    assert (tmp_path / "ssao-reference" / f"{body['key']}.png").is_file()

    # A cache hit: done at once, the same image, even for a new app (the cache is on disk).
    again = client.get("/api/ssao/reference", params=GOOD)
    assert again.status_code == 200 and again.json() == done
    with TestClient(create_app()) as other:
        assert other.get("/api/ssao/reference", params=GOOD).json() == done


def test_the_same_camera_rounded_is_the_same_key_and_others_queue(client):
    """View and projection are rounded to 1e-5, so float noise from the page is one key; a
    second request joins the job, and another radius is another job that waits its turn."""
    nudged = {**GOOD, "view": numbers(value + 1e-9 for value in VIEW)}
    other_radius = {**GOOD, "width": 16, "height": 16, "radius": 1.0}
    keys = [client.get("/api/ssao/reference", params=params).json()["key"] for params in (GOOD, nudged, other_radius)]
    assert keys[0] == keys[1] != keys[2]
    assert wait_until_done(client, other_radius)["key"] == keys[2]
    assert wait_until_done(client, nudged)["key"] == keys[0]


def test_a_failing_job_is_reported_with_its_reason(client, tmp_path, monkeypatch):
    """The worker computes the scene bytes the key was made from: here, a scene with a shape
    that does not exist."""
    scene = tmp_path / "broken.json"
    scene.write_text('{"objects": [{"name": "teapot", "shape": "teapot", "translate": [0, 0, 0], '
                     '"rotate": [0, 0, 0], "scale": [1, 1, 1]}]}')
    monkeypatch.setattr(OcclusionRequest, "scene_file", scene)
    deadline = time.monotonic() + DEADLINE
    while (body := client.get("/api/ssao/reference", params=GOOD).json())["status"] != "failed":
        assert body["status"] in ("queued", "computing") and time.monotonic() < deadline
        time.sleep(0.1)
    assert "teapot" in body["detail"]
    assert client.get("/api/ssao/reference", params=GOOD).json()["status"] in ("queued", "computing")  # tried again


class HeldWorker(Executor):
    """In place of the worker process: takes the jobs and leaves them pending until the
    test finishes one, so that how many are pending does not depend on how fast they run."""

    def __init__(self) -> None:
        self.jobs: list[Future] = []

    def submit(self, fn, /, *args, **kwargs) -> Future:
        job = Future()
        self.jobs.append(job)
        return job

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        for job in self.jobs:
            job.cancel()


def with_radius(radius: float) -> dict:
    return {**GOOD, "width": 16, "height": 16, "radius": radius}


def test_at_most_eight_references_pending_then_503_with_retry_after(tmp_path, monkeypatch):
    monkeypatch.setenv(storage.DATA_VARIABLE, str(tmp_path))
    worker = HeldWorker()
    monkeypatch.setattr(reference_jobs, "start_worker", lambda: worker)
    # One reference already in the cache, computed here for real.
    cached = with_radius(2.0)
    request = OcclusionRequest.rounded(list(VIEW), list(PROJECTION), 16, 16, radius=2.0)
    scene = OcclusionRequest.scene_file.read_bytes()
    key = request.key(scene)
    reference_jobs.compute(reference_jobs.cache_dir(), key, scene, request, 1 << 30)
    with TestClient(create_app()) as client:
        pending = [with_radius(0.1 * (index + 1)) for index in range(reference_jobs.MAX_PENDING)]
        for params in pending:
            assert client.get("/api/ssao/reference", params=params).status_code == 202
        assert len(worker.jobs) == reference_jobs.MAX_PENDING

        refused = client.get("/api/ssao/reference", params=with_radius(1.5))
        assert refused.status_code == 503
        assert int(refused.headers["retry-after"]) > 0
        spanish, english = refused.json()["detail"].split(" / ")
        assert "referencias pendientes" in spanish and "references pending" in english
        assert len(worker.jobs) == reference_jobs.MAX_PENDING  # refused, not queued

        # A pending key joins its job, a cached one is served: neither is a new job.
        again = client.get("/api/ssao/reference", params=pending[3])
        assert again.status_code == 202 and again.json()["status"] == "queued"
        served = client.get("/api/ssao/reference", params=cached)
        assert served.status_code == 200 and served.json()["key"] == key

        worker.jobs[0].set_result(None)  # one ends: there is room for the refused one
        assert client.get("/api/ssao/reference", params=with_radius(1.5)).status_code == 202


def entry_keys(directory) -> set[str]:
    return {path.name.split(".")[0] for path in directory.iterdir()}


def test_the_cache_keeps_the_most_recently_used_entries_under_its_limit(client, tmp_path, monkeypatch):
    cache = tmp_path / "ssao-reference"
    first, second, third, fourth = (wait_until_done(client, with_radius(radius))["key"]
                                    for radius in (0.2, 0.3, 0.4, 0.6))
    assert entry_keys(cache) == {first, second, third, fourth}  # under the default 200 MB
    # Another server's worker writing an entry (its progress file), the oldest of all.
    writing = "e" * 64
    for name in (f"{writing}.progress", f"{writing}.png"):
        (cache / name).write_bytes(b"0" * 100)
        os.utime(cache / name, (0, 0))
    entry = max(sum(path.stat().st_size for path in cache.glob(f"{key}.*")) for key in (first, second, third, fourth))

    # Room for about three entries: the next job evicts the two least recently used, and the
    # first one was used again (found in the cache, then its image served) after the second.
    assert client.get("/api/ssao/reference", params=with_radius(0.2)).status_code == 200
    assert client.get(f"/api/ssao/reference/{first}.png").status_code == 200
    monkeypatch.setenv(reference_jobs.CACHE_VARIABLE, str((3.5 * entry + 200) / 2**20))
    fifth = wait_until_done(client, with_radius(0.7))["key"]
    assert entry_keys(cache) == {first, fourth, fifth, writing}

    # A limit below one entry keeps only the entry just computed (and the one being written).
    monkeypatch.setenv(reference_jobs.CACHE_VARIABLE, "0")
    sixth = wait_until_done(client, with_radius(0.8))["key"]
    assert entry_keys(cache) == {sixth, writing}
    assert client.get("/api/ssao/reference", params=with_radius(0.2)).status_code == 202  # evicted: computed again
