"""Where PostgreSQL's programs are: the backups (server/admin.py) run `pg_dump` and
`pg_restore`, the tests (tests/postgres.py) `initdb` and `pg_ctl`."""

from __future__ import annotations

import glob
import shutil
from pathlib import Path


def postgres_binary(name: str) -> str | None:
    """On PATH, else in Debian's /usr/lib/postgresql/<version>/bin, which keeps the server's
    programs off PATH (of several versions, the newest: pg_dump reads servers up to its own version)."""
    found = shutil.which(name)
    if found:
        return found
    installed = sorted(glob.glob(f"/usr/lib/postgresql/*/bin/{name}"), key=_version)
    return installed[-1] if installed else None


def _version(path: str) -> tuple[int, ...]:
    """/usr/lib/postgresql/9.6/bin/x → (9, 6): as numbers, so that 15 comes after 9.6."""
    return tuple(int(part) for part in Path(path).parts[-3].split(".") if part.isdigit())
