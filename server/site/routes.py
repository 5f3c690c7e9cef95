"""The site's own routes: the health check and the API's documentation page."""

from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse

from server.site.pages import templates
from server.site.static import VENDOR_DIRS

router = APIRouter()


@router.get("/api/docs", include_in_schema=False, response_class=HTMLResponse)
def api_docs(request: Request) -> HTMLResponse:
    """Swagger UI from npm (/vendor/swagger-ui/), started by web/js/api-docs.js: nothing from
    another origin and no inline script, which the Content-Security-Policy would refuse."""
    context = {"title": request.app.title, "openapi_url": request.app.openapi_url}
    return templates.TemplateResponse(request, "api_docs.html", context)


@router.get("/healthz")
def healthz() -> dict:
    vendor = {name: path.is_dir() for name, path in VENDOR_DIRS.items()}
    return {"status": "ok" if all(vendor.values()) else "degraded", "vendor": vendor}
