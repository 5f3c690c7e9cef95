"""The lessons of the lecture, in its order, and each demo's parameter schema.

This is the single source of the parameters: `/api/demos` publishes it and every
lesson page embeds it, so the browser parses and validates the URL with exactly
the schema the server documents.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

from server.i18n import both_languages

ParamType = Literal["number", "int", "choice", "bool"]


@dataclass(frozen=True)
class Param:
    name: str
    type: ParamType
    default: Any
    minimum: float | None = None
    maximum: float | None = None
    step: float | None = None
    choices: tuple[str, ...] = ()
    nullable: bool = False  # None means "automatic" (used by width/height)
    group: str = "technique"  # "technique", "mistakes" or "view": panel section

    @property
    def label_key(self) -> str:
        return f"param.{self.name}"

    def choice_key(self, choice: str) -> str:
        return f"choice.{self.name}.{choice}"


@dataclass(frozen=True)
class Demo:
    slug: str
    section: str  # key of the lecture section it belongs to
    built: bool
    params: tuple[Param, ...] = field(default=())

    @property
    def title_key(self) -> str:
        return f"demo.{self.slug}.title"

    @property
    def summary_key(self) -> str:
        return f"demo.{self.slug}.summary"

    @property
    def canvas_key(self) -> str:
        """What the canvas shows, for the text alternative of a built lesson."""
        return f"demo.{self.slug}.canvas"


# Parameters every built demo understands: camera, canvas size and animation.
COMMON_PARAMS: tuple[Param, ...] = (
    Param("yaw", "number", 35.0, -180.0, 180.0, 1.0, group="view"),
    Param("pitch", "number", 28.0, -89.0, 89.0, 1.0, group="view"),
    Param("distance", "number", 9.0, 3.0, 30.0, 0.1, group="view"),
    Param("width", "int", None, 16, 4096, 1, nullable=True, group="view"),
    Param("height", "int", None, 16, 4096, 1, nullable=True, group="view"),
    Param("animate", "bool", False, group="view"),
    Param("buffer", "choice", "color", choices=("color", "depth", "stencil"), group="view"),
)

TRANSPARENCY_PARAMS: tuple[Param, ...] = (
    Param("selected", "choice", "green", choices=("red", "green", "blue", "cyan", "yellow")),
    Param("alpha", "number", 0.5, 0.0, 1.0, 0.01),
    Param("faces", "choice", "two-pass", choices=("none", "cull-back", "two-pass")),
    Param("view", "choice", "single", choices=("single", "compare-faces")),
    Param("sort", "choice", "back-to-front", choices=("back-to-front", "none", "front-to-back"), group="mistakes"),
    Param("depthWrite", "choice", "off", choices=("off", "on"), group="mistakes"),
    Param("order", "choice", "opaque-first", choices=("opaque-first", "transparent-first"), group="mistakes"),
    Param("blend", "choice", "over", choices=("over", "swapped"), group="mistakes"),
)

# The default light hangs the shadow of the tall caster past the floor's far edge,
# so stencil=off shows its mistake at once, and its marker is in the default view.
# lightY stays above every caster: a vertex above the light projects to its other side.
PROJECTIVE_SHADOW_PARAMS: tuple[Param, ...] = (
    Param("lightX", "number", -1.5, -6.0, 6.0, 0.1),
    Param("lightY", "number", 3.6, 2.6, 10.0, 0.1),
    Param("lightZ", "number", 0.6, -6.0, 6.0, 0.1),
    Param("shadowAlpha", "number", 0.6, 0.0, 1.0, 0.01),
    Param("floorTiltX", "number", 0.0, -30.0, 30.0, 1.0),
    Param("floorTiltZ", "number", 0.0, -30.0, 30.0, 1.0),
    Param("floorHeight", "number", 0.0, -1.0, 0.3, 0.05),
    Param("stencil", "choice", "on", choices=("on", "off"), group="mistakes"),
    Param("doubleBlend", "choice", "off", choices=("off", "on"), group="mistakes"),
    Param("polygonOffset", "choice", "on", choices=("on", "off"), group="mistakes"),
)

# Shadow mapping: bias and slopeBias are in depth-texture units (0..1). The defaults
# clear the acne of a 1024² map with PCF 3; bias=0 shows acne on the floor and bias
# 0.03 or more detaches the shadows (peter-panning). A 64² map needs a far larger bias.
SHADOW_MAPPING_PARAMS: tuple[Param, ...] = (
    Param("light", "choice", "spot", choices=("spot", "directional")),
    Param("lightX", "number", -4.0, -8.0, 8.0, 0.1),
    Param("lightY", "number", 5.0, 1.5, 12.0, 0.1),
    Param("lightZ", "number", 0.5, -8.0, 8.0, 0.1),
    Param("pcf", "choice", "3", choices=("1", "3", "5", "7")),
    Param("filter", "choice", "nearest", choices=("nearest", "linear")),
    Param("mapSize", "int", 1024, 64, 4096, 64, group="mistakes"),
    Param("bias", "number", 0.003, 0.0, 0.1, 0.0005, group="mistakes"),
    Param("slopeBias", "number", 0.001, 0.0, 0.02, 0.0001, group="mistakes"),
    Param("cullFrontInDepthPass", "choice", "off", choices=("off", "on"), group="mistakes"),
    Param("view", "choice", "scene", choices=("scene", "shadow-map", "light"), group="view"),
    Param("inset", "choice", "on", choices=("on", "off"), group="view"),
    Param("frustum", "choice", "off", choices=("off", "on"), group="view"),
)

# Mirrors: both planar methods of the lecture. textureSize is the render-to-texture
# resolution; stencil=off lets the reflected scene show outside the mirror («Límites»).
MIRROR_PARAMS: tuple[Param, ...] = (
    Param("mirror", "choice", "wall", choices=("floor", "wall")),
    Param("method", "choice", "stencil", choices=("texture", "stencil")),
    Param("textureSize", "int", 512, 64, 2048, 64),
    Param("mirrorAlpha", "number", 0.2, 0.0, 1.0, 0.01),
    Param("mirrorOffset", "number", 0.0, 0.0, 1.0, 0.01),
    Param("compare", "bool", False),
    Param("stencil", "choice", "on", choices=("on", "off"), group="mistakes"),
    Param("view", "choice", "scene", choices=("scene", "mirror-texture"), group="view"),
)

# SSAO: radius is in world units (the same for the SSAO and the ray-traced reference);
# strength scales the mean of the lecture's occlusion terms. noise=off drops the
# per-pixel rotation of the sample kernel (banding); blur=off|box are worse than
# bilateral at silhouettes. aoResolution=half runs passes 1–3 on a quarter of the
# pixels (as real-time engines do); view shows every intermediate buffer.
SSAO_PARAMS: tuple[Param, ...] = (
    Param("samples", "int", 16, 4, 64, 1),
    Param("radius", "number", 0.5, 0.05, 2.0, 0.05),
    Param("strength", "number", 2.5, 0.0, 4.0, 0.05),
    Param("blur", "choice", "bilateral", choices=("off", "box", "bilateral")),
    Param("aoResolution", "choice", "half", choices=("half", "full")),
    Param("compare", "bool", False),
    Param("noise", "choice", "on", choices=("on", "off"), group="mistakes"),
    Param(
        "view",
        "choice",
        "final",
        choices=("final", "no-ao", "ao-raw", "ao-blurred", "normals", "depth", "ground-truth", "error"),
        group="view",
    ),
)

# The lecture's sections, in its order; "intro" has text but no demo.
SECTIONS: tuple[str, ...] = ("intro", "transparency", "shadows", "mirrors", "ambient-occlusion")

DEMOS: tuple[Demo, ...] = (
    Demo("transparency", "transparency", built=True, params=TRANSPARENCY_PARAMS + COMMON_PARAMS),
    Demo("projective-shadows", "shadows", built=True, params=PROJECTIVE_SHADOW_PARAMS + COMMON_PARAMS),
    Demo("shadow-mapping", "shadows", built=True, params=SHADOW_MAPPING_PARAMS + COMMON_PARAMS),
    Demo("mirrors", "mirrors", built=True, params=MIRROR_PARAMS + COMMON_PARAMS),
    Demo("ssao", "ambient-occlusion", built=True, params=SSAO_PARAMS + COMMON_PARAMS),
)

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
        "url": f"/demos/{demo.slug}" if demo.built else None,
        "title": both_languages(demo.title_key),
        "summary": both_languages(demo.summary_key),
        "params": [param_schema(param) for param in demo.params],
    }
