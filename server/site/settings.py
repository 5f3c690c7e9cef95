"""The deployment's settings: every REALISMO_* variable, its type, default and meaning, in one
place. The server checks them all when it starts (`load_settings()`, by app.py, the graders
and the commands), and stops with a message that names the variable, in Spanish and English
(SettingsError). The modules that read one at each use (the data directory, the queue's
caps: a test may change them) call `load_settings()` again: it reads the environment as it
is now.

A list is written with commas. The configuration table of docs/configuration.md is made from this class
(`python -m server.site.settings`), and tests/site/test_settings.py checks that it is current.
"""

from __future__ import annotations

import os
from functools import lru_cache
from pathlib import Path
from typing import Annotated

from pydantic import Field, SecretStr, ValidationError, field_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict

from server.site.i18n import both_languages
from server.site.paths import ROOT

MIN_INSTRUCTOR_SECRET = 16
LOOPBACK_HOSTS = ("localhost", "127.0.0.1", "[::1]", "::1")
CommaList = Annotated[list[str], NoDecode]


class SettingsError(ValueError):
    """A REALISMO_* variable the server will not start with: the message names it."""


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="REALISMO_", extra="ignore", frozen=True, env_ignore_empty=True)

    # Where things are kept.
    data: Path = Field(ROOT / "data", description=(
        "The data directory: the SQLite database (without REALISMO_DATABASE), the grading queue "
        "(without REALISMO_QUEUE), the result images and the reference caches."))
    database: str | None = Field(None, description=(
        "The SQL database's URL, e.g. `postgresql+psycopg://user@host/realismo`; unset, SQLite in the data directory."))
    queue: str | None = Field(None, description=(
        "The grading queue's Redis URL, e.g. `redis://host:6379/0`, so that graders on other machines share it; "
        "unset, a SQLite queue in the data directory."))
    exercises: Path | None = Field(None, description=(
        "Another folder of exercises instead of `web/exercises/` (to try exercises out before adding them)."))
    reference_cache_mb: float = Field(200.0, ge=0.0, allow_inf_nan=False, description=(
        "The ray-traced references' cache, in MiB: the least recently used are deleted past it."))
    # Who may do what.
    instructor_secret: SecretStr | None = Field(None, description=(
        f"The instructor's secret, {MIN_INSTRUCTOR_SECRET} characters at least; unset, one is drawn on the first "
        "start, printed once and kept as a hash."))
    session_key: SecretStr | None = Field(None, description=(
        "The key that signs the session cookies; unset, one is drawn once and kept in the database, "
        "so that servers sharing it accept each other's."))
    max_body_bytes: int = Field(1024 * 1024, ge=64 * 1024, le=64 * 1024 * 1024, description=(
        "The largest request body any route takes: larger is a 413, answered before the body is read."))
    trusted_proxies: CommaList = Field([], description=(
        "The reverse proxies (addresses or networks) whose X-Forwarded-For and X-Forwarded-Proto are believed; "
        "never `*`, which would believe anyone."))
    allowed_hosts: CommaList = Field(list(LOOPBACK_HOSTS), description=(
        "The names the site answers to (the Host header); `python -m server --host ADDRESS` adds ADDRESS."))
    # The grading queue's caps.
    max_pending: int = Field(3, ge=1, description="The submissions one client may have waiting or grading at once.")
    max_pending_address: int = Field(30, ge=1, description=(
        "The anonymous submissions one address may have waiting, whatever cookies it sends."))
    max_queue: int = Field(500, ge=1, description="The submissions the whole queue holds: past it, 503.")
    anonymous_share: float = Field(0.5, ge=0.0, le=1.0, description=(
        "The part of the queue anonymous visitors may fill: the rest is always there for a class's students."))
    anonymous_days: float = Field(7.0, gt=0.0, le=3650.0, description=(
        "How many days an anonymous submission and its images are kept."))

    @field_validator("trusted_proxies", "allowed_hosts", mode="before")
    @classmethod
    def _comma_list(cls, value: object) -> object:
        if isinstance(value, str):
            return [item.strip() for item in value.split(",") if item.strip()]
        return value

    @field_validator("trusted_proxies")
    @classmethod
    def _no_wildcard(cls, value: list[str]) -> list[str]:
        if "*" in value:
            raise ValueError(" / ".join(both_languages("settings.any-proxy").values()))
        return value

    @field_validator("instructor_secret", mode="before")
    @classmethod
    def _strong_secret(cls, value: object) -> object:
        if value in (None, ""):
            return None  # unset: the server draws one (server/classroom/sessions.py)
        if isinstance(value, str) and len(value) < MIN_INSTRUCTOR_SECRET:
            texts = both_languages("settings.weak-secret").values()
            raise ValueError(" / ".join(text.format(length=len(value), least=MIN_INSTRUCTOR_SECRET) for text in texts))
        return value


def load_settings(**overrides: object) -> Settings:
    """The settings from the environment as it is now (and `overrides`, a test's); raises SettingsError."""
    if overrides:
        return _checked(**overrides)
    # Made again only when a REALISMO_* variable changes: making them takes milliseconds,
    # and the data directory is asked for at every request.
    return _from_environment(tuple(sorted(item for item in os.environ.items() if item[0].startswith("REALISMO_"))))


@lru_cache(maxsize=16)
def _from_environment(variables: tuple[tuple[str, str], ...]) -> Settings:
    return _checked()


def _checked(**overrides: object) -> Settings:
    try:
        return Settings(**overrides)
    except ValidationError as invalid:
        # Each problem as pydantic says it, never with the value (a secret's would be printed).
        problems = "; ".join(f"{variable(str(error['loc'][0]))}: {error['msg'].removeprefix('Value error, ')}"
                             for error in invalid.errors())
        texts = both_languages("settings.invalid").values()
        raise SettingsError("\n".join(text.format(problems=problems) for text in texts)) from None


CONFIGURATION_DOC = ROOT / "docs" / "configuration.md"
TABLE_START = "<!-- The variables: made from server/site/settings.py by `python -m server.site.settings`. -->"
TABLE_END = "<!-- End of the variables. -->"
TYPE_NAMES = {Path: "path", str: "text", SecretStr: "secret", int: "integer", float: "number"}


def variable(name: str) -> str:
    return f"REALISMO_{name.upper()}"


def _kind(field) -> str:
    """A field's type as the table says it, with its range: «integer ≥ 1»."""
    if getattr(field.annotation, "__origin__", None) is list:
        return "list (commas)"
    annotation = next(arm for arm in getattr(field.annotation, "__args__", (field.annotation,)) if arm is not type(None))
    bounds = [f"{symbol} {_number(getattr(rule, attribute))}" for rule in field.metadata
              for attribute, symbol in (("ge", "≥"), ("gt", ">"), ("le", "≤")) if hasattr(rule, attribute)]
    return ", ".join([TYPE_NAMES[annotation], *bounds])


def _number(value: float) -> str:
    return f"{value:,}".replace(",", " ") if isinstance(value, int) else f"{value:g}"


def _default(value: object) -> str:
    if value is None:
        return "unset"
    if isinstance(value, Path):
        return f"`{value.relative_to(ROOT)}/` in the checkout"
    if isinstance(value, list):
        return ", ".join(f"`{item}`" for item in value) or "none"
    return f"`{_number(value)}`" if isinstance(value, (int, float)) else f"`{value}`"


def configuration_table() -> str:
    """docs/configuration.md's table of every REALISMO_* variable, from Settings' fields."""
    rows = ["| variable | type | default | what it is |", "|---|---|---|---|"]
    rows += [f"| `{variable(name)}` | {_kind(field)} | {_default(field.default)} | {field.description} |"
             for name, field in Settings.model_fields.items()]
    return "\n".join(rows)


def with_configuration_table(text: str) -> str:
    """docs/configuration.md's text with its table of the variables made again."""
    before, _, rest = text.partition(TABLE_START + "\n")
    _, _, after = rest.partition(TABLE_END)
    return f"{before}{TABLE_START}\n{configuration_table()}\n{TABLE_END}{after}"


if __name__ == "__main__":
    CONFIGURATION_DOC.write_text(with_configuration_table(CONFIGURATION_DOC.read_text(encoding="utf-8")), encoding="utf-8")
    print(f"{CONFIGURATION_DOC.relative_to(ROOT)}: the table of the variables made again")
