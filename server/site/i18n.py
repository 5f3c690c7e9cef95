"""One message catalog (messages.toml), Spanish first with English beside it.

Each key holds `es` and `en`; a missing English text falls back to Spanish, so
the English side can be completed later without breaking a page.
"""

from __future__ import annotations

import tomllib
from functools import cache

from starlette.requests import Request

from server.site.paths import MESSAGES_PATH

LANGUAGES = ("es", "en")
DEFAULT_LANGUAGE = "es"
CATALOG_PATH = MESSAGES_PATH


@cache
def load_catalog() -> dict[str, dict[str, str]]:
    with CATALOG_PATH.open("rb") as handle:
        nested = tomllib.load(handle)
    return _flatten(nested)


def _flatten(table: dict, prefix: str = "") -> dict[str, dict[str, str]]:
    """Turns nested TOML tables into dotted keys; a table holding `es` is a message."""
    flat: dict[str, dict[str, str]] = {}
    for key, value in table.items():
        dotted = f"{prefix}{key}"
        if isinstance(value, dict) and "es" in value:
            nested = [name for name, item in value.items() if isinstance(item, dict)]
            if nested:  # [a.b] is a message, so [a.b.c] would never be found
                raise ValueError(f"{CATALOG_PATH.name}: message «{dotted}» also holds «{dotted}.{nested[0]}»")
            flat[dotted] = {lang: value[lang] for lang in LANGUAGES if lang in value}
        elif isinstance(value, dict):
            flat.update(_flatten(value, dotted + "."))
    return flat


def translate(key: str, lang: str) -> str:
    message = load_catalog().get(key)
    if message is None:
        raise KeyError(f"message '{key}' is not in {CATALOG_PATH.name}")
    return message.get(lang) or message[DEFAULT_LANGUAGE]


def both_languages(key: str) -> dict[str, str]:
    return {lang: translate(key, lang) for lang in LANGUAGES}


def choose_language(request: Request) -> tuple[str, str | None]:
    """The page language and, when `?lang=` was not understood, the rejected value.

    `?lang=` wins; otherwise the browser's Accept-Language preference, in its order.
    """
    asked = request.query_params.get("lang")
    if asked is not None:
        if asked in LANGUAGES:
            return asked, None
        return DEFAULT_LANGUAGE, asked
    return _from_accept_language(request.headers.get("accept-language", "")), None


def _from_accept_language(header: str) -> str:
    ranked: list[tuple[float, str]] = []
    for part in header.split(","):
        tag, _, params = part.strip().partition(";")
        quality = 1.0
        if params.strip().startswith("q="):
            try:
                quality = float(params.strip()[2:])
            except ValueError:
                continue
        ranked.append((quality, tag.strip().lower().split("-")[0]))
    for _, primary in sorted(ranked, key=lambda item: -item[0]):
        if primary in LANGUAGES:
            return primary
    return DEFAULT_LANGUAGE


def shown(value: float, digits: int, lang: str) -> str:
    """A number as the page's language writes it, to at most `digits` decimals: 0,003 in
    Spanish, 0.003 in English, 0,5 rather than 0,50, and − for minus."""
    text = f"{value:.{digits}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    text = text.replace("-", "−")
    return text.replace(".", ",") if lang == "es" else text
