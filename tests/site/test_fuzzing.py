"""Schemathesis against the app's own OpenAPI schema: for every route, a bounded number of
generated requests (valid and not), sent anonymously and as the instructor. None may get
a 5xx: bad input gets a 4xx that says what is wrong.

Left out, with the reason: the exercises' reference images, which wait for a grader's
browser and answer 503 «try again» by design when none is free (this app has none)."""

from __future__ import annotations

import pytest
import schemathesis
from hypothesis import HealthCheck, given, settings
from itsdangerous import URLSafeTimedSerializer

from server.app import create_app
from server.classroom.sessions import INSTRUCTOR_COOKIE, INSTRUCTOR_SALT, instructor_version, signing_key
from server.grading.queue import QUEUE_VARIABLE
from server.records.database import SQLITE_FILE
from server.records.storage import DATA_VARIABLE

EXAMPLES_PER_ROUTE = 30
NEEDS_A_GRADER = "/api/exercises/{exercise_id}/reference/{index}.png"


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    data = tmp_path_factory.mktemp("fuzzed")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv(DATA_VARIABLE, str(data))
        patch.delenv(QUEUE_VARIABLE, raising=False)
        yield create_app(database_url=f"sqlite:///{data / SQLITE_FILE}")


@pytest.fixture(scope="module")
def api_schema(site):
    return schemathesis.openapi.from_asgi("/api/openapi.json", site).exclude(path=NEEDS_A_GRADER)


@pytest.fixture(scope="module")
def as_instructor(site) -> dict[str, str]:
    payload = {"csrf": "t", "version": instructor_version(site.state.database)}
    cookie = URLSafeTimedSerializer(signing_key(site.state.database), salt=INSTRUCTOR_SALT).dumps(payload)
    return {"cookie": f"{INSTRUCTOR_COOKIE}={cookie}", "x-csrf-token": "t"}


@pytest.mark.slow
def test_no_request_gets_a_server_error(api_schema, as_instructor):
    """Each operation in turn (schemathesis's pytest plugin does not run under this pytest)."""
    operations = [result.ok() for result in api_schema.get_all_operations()]
    assert len(operations) > 20  # the whole API, not a schema that failed to load
    for operation in operations:
        @given(case=operation.as_strategy())
        @settings(max_examples=EXAMPLES_PER_ROUTE, deadline=None, suppress_health_check=list(HealthCheck),
                  database=None, derandomize=True)  # the same examples on every run: a red CI is a real bug
        def no_server_error(case) -> None:
            for headers in ({}, as_instructor):
                response = case.call(headers=headers)
                assert response.status_code < 500, (f"{case.method} {case.formatted_path}: {response.status_code} "
                                                    f"{response.text[:500]}")

        no_server_error()
