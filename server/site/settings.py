"""The deployment's settings: REALISMO_* variables, read and checked once, when the app is made.

    REALISMO_INSTRUCTOR_SECRET   the instructor's secret (at least 16 characters); unset, one is
                                 drawn on the first start and kept as a hash (server/classroom/sessions.py)
    REALISMO_MAX_BODY_BYTES      the largest request body any route takes (1 MiB): larger is a 413,
                                 answered before the body is read
    REALISMO_TRUSTED_PROXIES     the addresses (or networks) of the reverse proxies whose
                                 X-Forwarded-For and X-Forwarded-Proto are believed; none by default,
                                 so that nobody can claim another address (and never `*`, which
                                 would believe anyone)
    REALISMO_ALLOWED_HOSTS       the names the site answers to (the Host header); by default the
                                 loopback's, and `python -m server --host ADDRESS` adds ADDRESS
    REALISMO_ANONYMOUS_SHARE     the part of the grading queue that anonymous visitors may fill (0.5):
                                 the rest is always there for a class's students
    REALISMO_ANONYMOUS_DAYS      how long an anonymous submission and its images are kept (7 days)

A list is written with commas. A value out of its range stops the server with a message that
names the variable (SettingsError), in Spanish and English.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, SecretStr, ValidationError, field_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict

from server.site.i18n import both_languages

MIN_INSTRUCTOR_SECRET = 16
LOOPBACK_HOSTS = ("localhost", "127.0.0.1", "[::1]", "::1")
CommaList = Annotated[list[str], NoDecode]


class SettingsError(ValueError):
    """A REALISMO_* variable the server will not start with: the message names it."""


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="REALISMO_", extra="ignore", frozen=True)

    instructor_secret: SecretStr | None = None
    max_body_bytes: int = Field(1024 * 1024, ge=64 * 1024, le=64 * 1024 * 1024)
    trusted_proxies: CommaList = []
    allowed_hosts: CommaList = list(LOOPBACK_HOSTS)
    anonymous_share: float = Field(0.5, ge=0.0, le=1.0)
    anonymous_days: float = Field(7.0, gt=0.0, le=3650.0)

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
    """The settings from the environment (and `overrides`, a test's); raises SettingsError."""
    try:
        return Settings(**overrides)
    except ValidationError as invalid:
        # Each problem as pydantic says it, never with the value (a secret's would be printed).
        problems = "; ".join(f"REALISMO_{str(error['loc'][0]).upper()}: {error['msg'].removeprefix('Value error, ')}"
                             for error in invalid.errors())
        texts = both_languages("settings.invalid").values()
        raise SettingsError("\n".join(text.format(problems=problems) for text in texts)) from None
