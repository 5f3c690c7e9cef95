"""Static files: what the pages load from the site's own `web/` folder, and the few npm files they need.

`/static/` is an allow-list (PUBLIC_FILES): a folder the pages load from, and the kinds of
file they load from it. Anything else under `web/` (the exercises' solutions and known
answers, the quizzes' answers, the lessons' manifests, whatever is added later) answers
404, exactly as a missing file does, until it is put on the list.

Starlette's StaticFiles already answers with ETag and Last-Modified and honours
If-None-Match; we add the MIME types it may not know (GLSL, .mjs) and a
Cache-Control that makes browsers revalidate, so an edited shader shows at once.
"""

from __future__ import annotations

import json
import mimetypes
from collections.abc import Callable
from pathlib import Path

from markupsafe import Markup
from starlette.staticfiles import StaticFiles
from starlette.types import Scope

from server.site.paths import BUILD_DIR, NODE_MODULES

# What /static/ serves: a folder of web/ → the suffixes of the files the pages load from it.
# The lessons' manifests (js/lessons/*.toml) are read by the server, and the editor's source
# (js/editor/) is bundled into /vendor/editor/: no page loads either.
PUBLIC_FILES: dict[str, tuple[str, ...]] = {
    "js": (".js",),
    "shaders": (".vert", ".frag", ".glsl"),
    "css": (".css",),
    "img": (".svg", ".png"),
    "scenes": (".json",),
}
PRIVATE_FOLDERS = ("js/editor",)

# Only these folders of node_modules (and of the build) are served: what the pages import.
VENDOR_DIRS: dict[str, Path] = {
    "gl-matrix": NODE_MODULES / "gl-matrix" / "esm",
    "katex": NODE_MODULES / "katex" / "dist",
    "highlight": NODE_MODULES / "@highlightjs" / "cdn-assets" / "es",
    "highlight-styles": NODE_MODULES / "@highlightjs" / "cdn-assets" / "styles",
    "editor": BUILD_DIR / "editor",  # CodeMirror bundled by esbuild from web/js/editor/entry.js
    "swagger-ui": NODE_MODULES / "swagger-ui-dist",  # the API's documentation page, /api/docs
    # The instructor's charts load its UMD build as a classic script (window.Chart): the ES build
    # imports @kurkle/color by its bare name, which would put an import map on every page that draws one.
    "chartjs": NODE_MODULES / "chart.js" / "dist",
}

# The lessons import gl-matrix by its bare name. The pages carry this map inline (Chromium
# reads no import map from a file), and the Content-Security-Policy allows it by its hash.
IMPORT_MAP = Markup(json.dumps({"imports": {"gl-matrix": "/vendor/gl-matrix/index.js"}}))

for extension, mime in {
    ".glsl": "text/plain",
    ".vert": "text/plain",
    ".frag": "text/plain",
    ".mjs": "text/javascript",
    ".js": "text/javascript",
    ".woff2": "font/woff2",
}.items():
    mimetypes.add_type(mime, extension)


def is_public(relative: Path) -> bool:
    """Whether /static/ serves the file at `relative` (a path inside web/, as resolved)."""
    parts = relative.parts
    if len(parts) < 2 or ".." in parts or any(part.startswith(".") for part in parts):
        return False
    spelled = relative.as_posix().casefold()  # a case-insensitive disk finds js/Editor/ too
    return (relative.suffix in PUBLIC_FILES.get(parts[0], ())
            and not any(spelled.startswith(f"{private}/") for private in PRIVATE_FOLDERS))


class RevalidatedStaticFiles(StaticFiles):
    """`allowed`: which files under `directory` are served, by their resolved path inside it
    (however the URL spells it); None serves every file (an npm folder of VENDOR_DIRS)."""

    def __init__(self, *args, allowed: Callable[[Path], bool] | None = None, **kwargs):
        super().__init__(*args, **kwargs)
        self.allowed = allowed
        self.root = Path(self.directory).resolve() if self.directory is not None else None

    def lookup_path(self, path: str):
        full_path, stat_result = super().lookup_path(path)
        if stat_result is not None and self.allowed is not None and not self._allowed(Path(full_path)):
            return "", None  # exactly what a missing file gives: a 404 that says nothing more
        return full_path, stat_result

    def _allowed(self, path: Path) -> bool:
        resolved = path.resolve()
        return resolved.is_relative_to(self.root) and self.allowed(resolved.relative_to(self.root))

    async def get_response(self, path: str, scope: Scope):
        response = await super().get_response(path, scope)
        response.headers.setdefault("Cache-Control", "no-cache")
        if response.media_type and response.media_type.startswith("text/") and "charset" not in (
            response.headers.get("content-type", "")
        ):
            response.headers["content-type"] = f"{response.media_type}; charset=utf-8"
        return response
