"""Routes of the lessons' ray-traced references (their view=ground-truth and view=error).

    GET /api/ssao/reference?view=<16>&projection=<16>&width=W&height=H&radius=R
        → {key, status: done|queued|computing|failed, progress, image, seconds, detail,
           width, height, radius, rays}; 200 when done, 202 while it is not.
    GET /api/shadow-mapping/reference?view=<16>&projection=<16>&width=W&height=H
            &lightX=X&lightY=Y&lightZ=Z&lightSize=S
        → the same, with width, height, lightX, lightY, lightZ, lightSize, samples.
    GET /api/<kind>/reference/<key>.png → the image, immutable (the key is a content hash).

Both kinds are made by one route factory, `_reference_routes`, from a function that
reads and checks the kind's query parameters (the lesson's own ranges, from the
catalog) into its request (server/references/kinds.py). The page polls the first route
until it says done, showing the progress meanwhile.
Every bad parameter is a 422 whose detail names it and says what it must be (the
constraints /api/openapi.json documents for it). A new reference while
MAX_PENDING others are pending is a 503 with Retry-After: the page waits that long
and asks again.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import AsyncIterator, Callable, Coroutine
from contextlib import asynccontextmanager
from typing import Annotated, Any

import numpy as np
from fastapi import APIRouter, Depends, FastAPI, HTTPException, Query, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse, Response
from fastapi.routing import APIRoute

from server.lessons.catalog import DEMOS_BY_SLUG
from server.references.jobs import (
    KEY,
    MAX_PENDING,
    Busy,
    ReferenceJobs,
    ReferenceRequest,
    cache_dir,
    image_path,
    mark_used,
)
from server.references.kinds import AreaLightRequest, OcclusionRequest
from server.references.ray_scene import column_major
from server.site.i18n import both_languages

SIZE_RANGE = (16, 512)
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


def _lesson_number(slug: str, name: str) -> Any:
    """A number in the range of the lesson's parameter of that name (its manifest's, through the catalog)."""
    param = next(param for param in DEMOS_BY_SLUG[slug].params if param.name == name)
    return Annotated[float, Query(ge=param.minimum, le=param.maximum, allow_inf_nan=False,
                                  description=f"a number from {param.minimum} to {param.maximum}")]


Radius = _lesson_number("ssao", "radius")
LightX = _lesson_number("shadow-mapping", "lightX")
LightY = _lesson_number("shadow-mapping", "lightY")
LightZ = _lesson_number("shadow-mapping", "lightZ")
LightSize = _lesson_number("shadow-mapping", "lightSize")


def _invalid(message: str) -> HTTPException:
    return HTTPException(status_code=422, detail=message)


class _NamedErrors(APIRoute):
    """A route whose bad parameters are a 422 with one sentence per parameter, naming it and
    saying what it must be (the page shows the detail), in place of FastAPI's list of errors."""

    def get_route_handler(self) -> Callable[[Request], Coroutine[None, None, Response]]:
        handler = super().get_route_handler()
        # The route's own query parameters and those of the function that reads its request.
        dependants = [self.dependant, *self.dependant.dependencies]
        requirements = {field.alias: field.field_info.description
                        for dependant in dependants for field in dependant.query_params}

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


def _camera(view: str, projection: str) -> tuple[list[float], list[float]]:
    return _matrix("view", view), _matrix("projection", projection)


# Each kind's query parameters, read into its request (a dependency of its route).
def occlusion_request(view: Matrix, projection: Matrix, width: Size, height: Size, radius: Radius) -> OcclusionRequest:
    return OcclusionRequest.rounded(*_camera(view, projection), width, height, radius=radius)


def area_light_request(
    view: Matrix, projection: Matrix, width: Size, height: Size,
    lightX: LightX, lightY: LightY, lightZ: LightZ, lightSize: LightSize,  # the lesson's names
) -> AreaLightRequest:
    return AreaLightRequest.rounded(*_camera(view, projection), width, height,
                                    lightX=lightX, lightY=lightY, lightZ=lightZ, lightSize=lightSize)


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
    _reference_routes(router, jobs, OcclusionRequest, occlusion_request)
    _reference_routes(router, jobs, AreaLightRequest, area_light_request)
    return router


def _reference_routes(
    router: APIRouter, jobs: ReferenceJobs, request_type: type[ReferenceRequest],
    read_request: Callable[..., ReferenceRequest],
) -> None:
    """The two routes of one kind of reference, its query parameters those of `read_request`;
    the OpenAPI page describes it with the request type's docstring."""
    kind = request_type.kind
    prefix = f"/api/{kind}/reference"

    # Depends() as the default, not in an Annotated hint: a string annotation cannot name the local read_request.
    @router.get(prefix, name=f"{kind}-reference", summary=f"The {kind} lesson's ray-traced reference",
                description=inspect.cleandoc(request_type.__doc__))
    def reference(request: ReferenceRequest = Depends(read_request)) -> JSONResponse:
        _invertible("view", request.view)
        _invertible("projection", request.projection)
        try:
            answer = jobs.status(request)
        except Busy as busy:
            raise _busy(busy) from None
        return JSONResponse(
            answer, status_code=200 if answer["status"] == "done" else 202, headers={"Cache-Control": "no-store"}
        )

    @router.get(f"{prefix}/{{key}}.png", name=f"{kind}-reference-image",
                summary=f"The image of a {kind} reference, by the key its status gave")
    def cached_reference_png(key: str) -> FileResponse:
        path = image_path(cache_dir(), key) if KEY.fullmatch(key) else None
        if path is None or not path.is_file():
            raise HTTPException(status_code=404, detail="no such reference image")
        mark_used(cache_dir(), key)
        return FileResponse(path, media_type="image/png", headers={"Cache-Control": "public, max-age=31536000, immutable"})
