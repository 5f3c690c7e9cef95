"""Static files: the site's own `web/` folder and the few npm files it needs.

Starlette's StaticFiles already answers with ETag and Last-Modified and honours
If-None-Match; we add the MIME types it may not know (GLSL, .mjs) and a
Cache-Control that makes browsers revalidate, so an edited shader shows at once.
"""

from __future__ import annotations

import mimetypes
from pathlib import Path

from starlette.staticfiles import StaticFiles
from starlette.types import Scope

ROOT = Path(__file__).resolve().parent.parent
WEB_DIR = ROOT / "web"
NODE_MODULES = ROOT / "node_modules"

# Only these folders of node_modules are served: what the pages import.
VENDOR_DIRS: dict[str, Path] = {
    "gl-matrix": NODE_MODULES / "gl-matrix" / "esm",
    "katex": NODE_MODULES / "katex" / "dist",
    "highlight": NODE_MODULES / "@highlightjs" / "cdn-assets" / "es",
    "highlight-styles": NODE_MODULES / "@highlightjs" / "cdn-assets" / "styles",
}

for extension, mime in {
    ".glsl": "text/plain",
    ".vert": "text/plain",
    ".frag": "text/plain",
    ".mjs": "text/javascript",
    ".js": "text/javascript",
    ".woff2": "font/woff2",
}.items():
    mimetypes.add_type(mime, extension)


class RevalidatedStaticFiles(StaticFiles):
    async def get_response(self, path: str, scope: Scope):
        response = await super().get_response(path, scope)
        response.headers.setdefault("Cache-Control", "no-cache")
        if response.media_type and response.media_type.startswith("text/") and "charset" not in (
            response.headers.get("content-type", "")
        ):
            response.headers["content-type"] = f"{response.media_type}; charset=utf-8"
        return response
