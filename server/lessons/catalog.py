"""The lessons of the lecture, in its order, and each demo's parameter schema.

Each lesson declares itself in its manifest, `web/js/lessons/<slug>.toml`
(server/lessons/manifest.py reads and checks it); this module gathers them with the
parameters every lesson shares, and is the one place the rest of the site asks:
`/api/demos` publishes the schema and every lesson page embeds it, so the browser
parses and validates the URL with exactly the schema the server documents.
"""

from __future__ import annotations

from typing import Any

from server.lessons.manifest import Demo, Param, load_lessons
from server.site.i18n import both_languages
from server.site.paths import WEB_DIR

LESSONS_DIR = WEB_DIR / "js" / "lessons"

# Parameters every built demo understands: camera, canvas size, animation, the buffer
# shown, and timing (each pass's GPU time: web/js/core/timing.js).
COMMON_PARAMS: tuple[Param, ...] = (
    Param("yaw", "number", 35.0, -180.0, 180.0, 1.0, group="view"),
    Param("pitch", "number", 28.0, -89.0, 89.0, 1.0, group="view"),
    Param("distance", "number", 9.0, 3.0, 30.0, 0.1, group="view"),
    Param("width", "int", None, 16, 4096, 1, nullable=True, group="view"),
    Param("height", "int", None, 16, 4096, 1, nullable=True, group="view"),
    Param("animate", "bool", False, group="view"),
    Param("buffer", "choice", "color", choices=("color", "depth", "stencil"), group="view"),
    Param("timing", "choice", "off", choices=("off", "on"), group="view"),
)

# The lecture's sections, in its order; "intro" has text but no demo.
SECTIONS: tuple[str, ...] = ("intro", "transparency", "shadows", "mirrors", "ambient-occlusion")

DEMOS: tuple[Demo, ...] = load_lessons(LESSONS_DIR, COMMON_PARAMS, SECTIONS)
DEMOS_BY_SLUG: dict[str, Demo] = {demo.slug: demo for demo in DEMOS}


def param_schema(param: Param) -> dict[str, Any]:
    """A parameter as published by /api/demos and embedded in the lesson page."""
    schema: dict[str, Any] = {
        "name": param.name,
        "type": param.type,
        "default": param.default,
        "group": param.group,
        "label": both_languages(param.label_key),
    }
    if param.type in ("number", "int"):
        schema["range"] = {"min": param.minimum, "max": param.maximum, "step": param.step}
        schema["nullable"] = param.nullable
    if param.type == "choice":
        schema["choices"] = [
            {"value": choice, "label": both_languages(param.choice_key(choice))} for choice in param.choices
        ]
    return schema


def demo_schema(demo: Demo) -> dict[str, Any]:
    return {
        "slug": demo.slug,
        "section": demo.section,
        "status": "built" if demo.built else "coming",
        "url": demo.url if demo.built else None,
        "title": both_languages(demo.title_key),
        "summary": both_languages(demo.summary_key),
        "params": [param_schema(param) for param in demo.params],
        "beyond": beyond_schema(demo),
    }


def beyond_schema(demo: Demo) -> dict[str, Any] | None:
    """The lesson's page beyond the lecture and what it explains: the lesson page's script
    points there when its state uses any of it (web/js/page.js)."""
    if demo.beyond is None or not demo.built:
        return None
    return {
        "url": demo.beyond_url,
        "title": both_languages(demo.beyond_title_key),
        "summary": both_languages(demo.beyond_summary_key),
        "params": list(demo.beyond.params),
        "choices": {name: list(values) for name, values in demo.beyond.choices.items()},
    }
