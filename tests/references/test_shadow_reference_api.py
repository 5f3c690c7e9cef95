"""The route of the shadow-mapping lesson's ground truth, /api/shadow-mapping/reference:
the same job queue, worker and cache as SSAO's (tests/references/test_ssao_reference_api.py), its
own parameters (the lesson's ranges), and an image that is server/references/area_light.py's
visibility at the camera asked for."""

from __future__ import annotations

import numpy as np
import pytest
from fastapi.testclient import TestClient

import server.records.storage as storage
import server.references.jobs as reference_jobs
from server.app import create_app
from server.lessons.catalog import DEMOS_BY_SLUG
from server.references import area_light, ray_scene
from server.site.png import decode_png
from tests.references.test_ssao_reference_api import GOOD as SSAO_GOOD
from tests.references.test_ssao_reference_api import HeldWorker, as_the_page_prints, assert_names, numbers, wait_until_done

ROUTE = "/api/shadow-mapping/reference"
WIDTH, HEIGHT = 48, 32
VIEW, PROJECTION = ray_scene.orbit_camera(**ray_scene.DEFAULT_CAMERA, aspect=WIDTH / HEIGHT)
LIGHT = {"lightX": -4.0, "lightY": 5.0, "lightZ": 0.5, "lightSize": 0.5}
GOOD = {"view": numbers(VIEW), "projection": numbers(PROJECTION), "width": WIDTH, "height": HEIGHT, **LIGHT}
PARAMS = {param.name: param for param in DEMOS_BY_SLUG["shadow-mapping"].params}


@pytest.fixture
def client(tmp_path, monkeypatch):
    """A fresh app (its own worker) and an empty cache."""
    monkeypatch.setenv(storage.DATA_VARIABLE, str(tmp_path))
    with TestClient(create_app(), raise_server_exceptions=False) as test_client:
        yield test_client


@pytest.mark.parametrize(
    "change, parameter",
    [
        ({"view": None}, "view"),
        ({"projection": numbers(PROJECTION[:15])}, "projection"),
        ({"view": numbers([0] * 16)}, "view"),
        ({"width": 513}, "width"),
        ({"height": None}, "height"),
        ({"lightX": 8.5}, "lightX"),
        ({"lightX": None}, "lightX"),
        ({"lightY": 1.0}, "lightY"),
        ({"lightY": "high"}, "lightY"),
        ({"lightZ": "nan"}, "lightZ"),
        ({"lightZ": "-inf"}, "lightZ"),
        ({"lightSize": 0.01}, "lightSize"),
        ({"lightSize": 2.5}, "lightSize"),
        ({"lightSize": None}, "lightSize"),
    ],
)
def test_bad_parameters_are_422_naming_the_parameter(client, change, parameter):
    params = {name: value for name, value in {**GOOD, **change}.items() if value is not None}
    assert_names(client.get(ROUTE, params=params), parameter)


def test_every_bad_parameter_is_named_at_once_with_the_lessons_ranges(client):
    params = {**GOOD, "lightY": 0, "lightSize": "NaN"}
    del params["lightX"]
    assert client.get(ROUTE, params=params).json()["detail"].split("; ") == [
        "lightX is required: a number from -8.0 to 8.0",
        "lightY must be a number from 1.5 to 12.0",
        "lightSize must be a number from 0.05 to 2.0",
    ]


def test_the_openapi_page_documents_each_parameter_with_the_lessons_bounds(client):
    operation = client.get("/api/openapi.json").json()["paths"][ROUTE]["get"]
    parameters = {parameter["name"]: parameter for parameter in operation["parameters"]}
    assert list(parameters) == ["view", "projection", "width", "height", "lightX", "lightY", "lightZ", "lightSize"]
    assert all(parameter["in"] == "query" and parameter["required"] for parameter in parameters.values())
    assert all(parameter["description"] for parameter in parameters.values())
    for name in LIGHT:
        schema = parameters[name]["schema"]
        assert (schema["type"], schema["minimum"], schema["maximum"]) == ("number", PARAMS[name].minimum,
                                                                            PARAMS[name].maximum)
    schema = parameters["width"]["schema"]
    assert (schema["type"], schema["minimum"], schema["maximum"]) == ("integer", 16, 512)
    assert "/api/shadow-mapping/reference/{key}.png" in client.get("/api/openapi.json").json()["paths"]


def test_the_pages_format_is_accepted(client):
    page = {"view": as_the_page_prints(VIEW), "projection": as_the_page_prints(PROJECTION),
            "width": "16", "height": "16", "lightX": "-4", "lightY": "5", "lightZ": "0.5", "lightSize": "0.5"}
    response = client.get(ROUTE, params=page)
    assert response.status_code in (200, 202), response.json()


def rounded(values) -> list[float]:
    return [round(value, 5) + 0.0 for value in values]


def test_a_reference_is_computed_aside_then_its_pixels_are_the_visibility(client, tmp_path):
    first = client.get(ROUTE, params=GOOD)
    assert first.status_code == 202
    body = first.json()
    assert body["status"] in ("queued", "computing") and 0 <= body["progress"] <= 1
    assert {name: body[name] for name in ("width", "height", *LIGHT, "samples")} == {
        "width": WIDTH, "height": HEIGHT, **LIGHT, "samples": area_light.SAMPLES}
    assert len(body["key"]) == 64

    done = wait_until_done(client, GOOD, ROUTE)
    assert done["key"] == body["key"] and done["image"] == f"{ROUTE}/{body['key']}.png" and done["seconds"] > 0
    image = client.get(done["image"])
    assert image.status_code == 200 and image.headers["content-type"] == "image/png"
    assert "immutable" in image.headers["cache-control"]
    pixels = decode_png(image.content)
    truth = area_light.visibility_image(area_light.load_scene(), rounded(VIEW), rounded(PROJECTION), WIDTH, HEIGHT,
                                        (LIGHT["lightX"], LIGHT["lightY"], LIGHT["lightZ"]), LIGHT["lightSize"])
    background = np.isnan(truth)
    assert pixels.shape == (HEIGHT, WIDTH, 4) and background.any() and not background.all()
    assert np.array_equal(pixels[..., 3] == 0, background) and np.all(pixels[~background, 3] == 255)
    assert np.all(pixels[background, :3] == 0)
    for channel in range(3):
        assert np.array_equal(pixels[~background, channel], np.round(255 * truth[~background]).astype(np.uint8))
    assert (tmp_path / "ssao-reference" / f"{body['key']}.png").is_file()  # the one cache of both kinds

    again = client.get(ROUTE, params=GOOD)  # a cache hit, for a new app too
    assert again.status_code == 200 and again.json() == done
    with TestClient(create_app()) as other:
        assert other.get(ROUTE, params=GOOD).json() == done


def test_the_two_kinds_never_share_a_key_and_share_the_worker(client):
    """The same camera and size: another scene file and other fields, so another key; both
    computed by the one worker, each served under its own route."""
    ssao = {**SSAO_GOOD, "view": GOOD["view"], "projection": GOOD["projection"], "width": WIDTH, "height": HEIGHT}
    shadow, occlusion = wait_until_done(client, GOOD, ROUTE), wait_until_done(client, ssao)
    assert shadow["key"] != occlusion["key"]
    assert shadow["image"].startswith(ROUTE) and occlusion["image"].startswith("/api/ssao/reference/")
    other_light = {**GOOD, "lightSize": 1.0}
    assert client.get(ROUTE, params=other_light).json()["key"] not in (shadow["key"], occlusion["key"])


def test_pending_references_of_both_kinds_count_towards_the_limit(tmp_path, monkeypatch):
    monkeypatch.setenv(storage.DATA_VARIABLE, str(tmp_path))
    worker = HeldWorker()
    monkeypatch.setattr(reference_jobs, "start_worker", lambda: worker)
    with TestClient(create_app()) as client:
        for index in range(reference_jobs.MAX_PENDING - 1):
            assert client.get(ROUTE, params={**GOOD, "lightSize": 0.1 * (index + 1)}).status_code == 202
        assert client.get("/api/ssao/reference", params=SSAO_GOOD).status_code == 202
        refused = client.get(ROUTE, params={**GOOD, "lightSize": 1.5})
        assert refused.status_code == 503 and int(refused.headers["retry-after"]) > 0
        assert "references pending" in refused.json()["detail"]
        assert len(worker.jobs) == reference_jobs.MAX_PENDING
        again = client.get(ROUTE, params={**GOOD, "lightSize": 0.2})  # pending: joins its job
        assert again.status_code == 202 and again.json()["status"] == "queued"
        worker.jobs[0].set_result(None)
        assert client.get(ROUTE, params={**GOOD, "lightSize": 1.5}).status_code == 202


@pytest.mark.parametrize("name", ["0" * 64, "f" * 63, "..", "x" * 64])
def test_unknown_or_malformed_keys_are_404(client, name):
    assert client.get(f"{ROUTE}/{name}.png").status_code == 404
