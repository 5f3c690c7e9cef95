"""JSON routes: the demo catalog and the health check."""

from __future__ import annotations

from fastapi import APIRouter

from server.catalog import DEMOS, demo_schema
from server.static import VENDOR_DIRS

router = APIRouter()


@router.get("/api/demos")
def demos() -> dict:
    return {"demos": [demo_schema(demo) for demo in DEMOS]}


@router.get("/healthz")
def healthz() -> dict:
    vendor = {name: path.is_dir() for name, path in VENDOR_DIRS.items()}
    return {"status": "ok" if all(vendor.values()) else "degraded", "vendor": vendor}
