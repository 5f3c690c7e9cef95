"""Routes of the SSAO lesson's ray-traced reference (view=ground-truth and view=error).

    GET /api/ssao/reference?view=<16>&projection=<16>&width=W&height=H&radius=R
        → {key, status: done|queued|computing|failed, progress, image, seconds, detail,
           width, height, radius, rays}; 200 when done, 202 while it is not.
    GET /api/ssao/reference/<key>.png → the image, immutable (the key is a content hash).

The page polls the first route until it says done, showing the progress meanwhile.
Every bad parameter is a 422 whose detail names it and says what it must be (the
constraints /api/openapi.json documents for it). A new reference while
MAX_PENDING others are pending is a 503 with Retry-After: the page waits that long
and asks again.
"""

from __future__ import annotations

import math
from collections.abc import AsyncIterator, Callable, Coroutine
from contextlib import asynccontextmanager
from typing import Annotated

import numpy as np
from fastapi import APIRouter, FastAPI, HTTPException, Query, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse, Response
from fastapi.routing import APIRoute

from server.ambient_occlusion import column_major
from server.i18n import both_languages
from server.reference_jobs import (
    KEY, MAX_PENDING, Busy, ReferenceJobs, ReferenceRequest, cache_dir, image_path, mark_used,
)

SIZE_RANGE = (16, 512)
RADIUS_RANGE = (0.05, 2.0)  # the lesson's radius parameter
# Beyond this condition number a camera matrix is singular for all practical purposes.
MAX_CONDITION = 1e12
# A matrix as the page sends it: 16 decimal numbers joined by commas, as JavaScript prints them.
NUMBER = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
MATRIX_PATTERN = rf"^{NUMBER}(?:,{NUMBER}){{15}}$"
MATRIX_TEXT = "16 comma-separated finite numbers, column-major as gl-matrix stores them"

# Each parameter's constraints, which FastAPI checks and the OpenAPI page documents;
# the description is also what a 422 says the parameter must be.
Matrix = Annotated[str, Query(pattern=MATRIX_PATTERN, description=MATRIX_TEXT)]
Size = Annotated[int, Query(ge=SIZE_RANGE[0], le=SIZE_RANGE[1],
                            description=f"an integer from {SIZE_RANGE[0]} to {SIZE_RANGE[1]}, in pixels")]
Radius = Annotated[float, Query(ge=RADIUS_RANGE[0], le=RADIUS_RANGE[1], allow_inf_nan=False,
                                description=f"a number from {RADIUS_RANGE[0]} to {RADIUS_RANGE[1]}")]


def _invalid(message: str) -> HTTPException:
    return HTTPException(status_code=422, detail=message)


class _NamedErrors(APIRoute):
    """A route whose bad parameters are a 422 with one sentence per parameter, naming it and
    saying what it must be (the page shows the detail), in place of FastAPI's list of errors."""

    def get_route_handler(self) -> Callable[[Request], Coroutine[None, None, Response]]:
        handler = super().get_route_handler()
        requirements = {field.alias: field.field_info.description for field in self.dependant.query_params}

        async def named_errors(request: Request) -> Response:
            try:
                return await handler(request)
            except RequestValidationError as error:
                raise _invalid("; ".join(_sentence(problem, requirements) for problem in error.errors())) from None

        return named_errors


def _sentence(problem: dict, requirements: dict[str, str | None]) -> str:
    name = str(problem["loc"][-1])
    requirement = requirements.get(name)
    if requirement is None:
        return f"{name}: {problem['msg']}"
    return f"{name} is required: {requirement}" if problem["type"] == "missing" else f"{name} must be {requirement}"


def _matrix(name: str, text: str) -> list[float]:
    """The numbers of a text that matched MATRIX_PATTERN; one too large for a float is infinite."""
    values = [float(part) for part in text.split(",")]
    if not all(math.isfinite(value) for value in values):
        raise _invalid(f"{name} must be {MATRIX_TEXT}")
    return values


def _invertible(name: str, values: tuple[float, ...]) -> None:
    condition = np.linalg.cond(column_major(values))
    if not condition < MAX_CONDITION:
        raise _invalid(f"{name} is not an invertible matrix")


def _busy(busy: Busy) -> HTTPException:
    """The page shows its own text; this one is for whoever calls the API: in both languages."""
    texts = both_languages("ssao.reference-busy").values()
    detail = " / ".join(text.format(jobs=MAX_PENDING, seconds=busy.retry_after) for text in texts)
    headers = {"Retry-After": str(busy.retry_after), "Cache-Control": "no-store"}
    return HTTPException(status_code=503, detail=detail, headers=headers)


def create_router() -> APIRouter:
    """One router, and one set of jobs, per app: an app that shuts down does not cancel another's work."""
    jobs = ReferenceJobs()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        yield
        jobs.shutdown()

    router = APIRouter(lifespan=lifespan, route_class=_NamedErrors)

    @router.get("/api/ssao/reference")
    def reference(view: Matrix, projection: Matrix, width: Size, height: Size, radius: Radius) -> JSONResponse:
        request = ReferenceRequest.rounded(_matrix("view", view), _matrix("projection", projection), width, height,
                                           radius)
        _invertible("view", request.view)
        _invertible("projection", request.projection)
        try:
            answer = jobs.status(request)
        except Busy as busy:
            raise _busy(busy) from None
        return JSONResponse(
            answer, status_code=200 if answer["status"] == "done" else 202, headers={"Cache-Control": "no-store"}
        )

    @router.get("/api/ssao/reference/{key}.png")
    def cached_reference_png(key: str) -> FileResponse:
        path = image_path(cache_dir(), key) if KEY.fullmatch(key) else None
        if path is None or not path.is_file():
            raise HTTPException(status_code=404, detail="no such reference image")
        mark_used(cache_dir(), key)
        return FileResponse(path, media_type="image/png", headers={"Cache-Control": "public, max-age=31536000, immutable"})

    return router
