"""Routes of the SSAO lesson's ray-traced reference (view=ground-truth and view=error).

    GET /api/ssao/reference?view=<16>&projection=<16>&width=W&height=H&radius=R
        → {key, status: done|queued|computing|failed, progress, image, seconds, detail,
           width, height, radius, rays}; 200 when done, 202 while it is not.
    GET /api/ssao/reference/<key>.png → the image, immutable (the key is a content hash).

The page polls the first route until it says done, showing the progress meanwhile.
Every bad parameter is a 422 whose detail names it. A new reference while
MAX_PENDING others are pending is a 503 with Retry-After: the page waits that long
and asks again.
"""

from __future__ import annotations

import math
from contextlib import asynccontextmanager
from typing import AsyncIterator

import numpy as np
from fastapi import APIRouter, FastAPI, HTTPException
from fastapi.responses import FileResponse, JSONResponse

from server.ambient_occlusion import column_major
from server.i18n import both_languages
from server.reference_jobs import (
    KEY, MAX_PENDING, Busy, ReferenceJobs, ReferenceRequest, cache_dir, image_path, mark_used,
)

SIZE_RANGE = (16, 512)
RADIUS_RANGE = (0.05, 2.0)  # the lesson's radius parameter
# Beyond this condition number a camera matrix is singular for all practical purposes.
MAX_CONDITION = 1e12


def _invalid(message: str) -> HTTPException:
    return HTTPException(status_code=422, detail=message)


def _matrix(name: str, text: str | None) -> list[float]:
    if text is None:
        raise _invalid(f"{name} is required: 16 comma-separated numbers, column-major as gl-matrix stores them")
    parts = text.split(",")
    if len(parts) != 16:
        raise _invalid(f"{name} must have 16 comma-separated numbers, not {len(parts)}")
    try:
        values = [float(part) for part in parts]
    except ValueError:
        raise _invalid(f"{name} must have 16 comma-separated numbers") from None
    if not all(math.isfinite(value) for value in values):
        raise _invalid(f"{name} must hold finite numbers only")
    return values


def _number(name: str, text: str | None, low: float, high: float, integer: bool = False) -> float:
    kind = "an integer" if integer else "a number"
    try:
        value = int(text) if integer else float(text)
    except (TypeError, ValueError):
        value = math.nan
    if not low <= value <= high:  # also NaN, infinity and a missing value
        raise _invalid(f"{name} must be {kind} from {low} to {high}")
    return value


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

    router = APIRouter(lifespan=lifespan)

    @router.get("/api/ssao/reference")
    def reference(
        view: str | None = None,
        projection: str | None = None,
        width: str | None = None,
        height: str | None = None,
        radius: str | None = None,
    ) -> JSONResponse:
        request = ReferenceRequest.rounded(
            _matrix("view", view),
            _matrix("projection", projection),
            int(_number("width", width, *SIZE_RANGE, integer=True)),
            int(_number("height", height, *SIZE_RANGE, integer=True)),
            _number("radius", radius, *RADIUS_RANGE),
        )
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
    def reference_image(key: str) -> FileResponse:
        path = image_path(cache_dir(), key) if KEY.fullmatch(key) else None
        if path is None or not path.is_file():
            raise HTTPException(status_code=404, detail="no such reference image")
        mark_used(cache_dir(), key)
        return FileResponse(path, media_type="image/png", headers={"Cache-Control": "public, max-age=31536000, immutable"})

    return router
