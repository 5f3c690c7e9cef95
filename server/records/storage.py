"""The server's data directory and how files in it are written.

Everything the server keeps lives under `$REALISMO_DATA` (default `<repo>/data/`): the
submissions and their results (server/grading/queue.py), the exercises' references
(server/grading/grade.py) and the SSAO reference cache (server/references/jobs.py).
Servers and graders may share the folder, so a file is replaced whole, never rewritten.
"""

from __future__ import annotations

import os
import uuid
from pathlib import Path

from server.site.settings import load_settings

DATA_VARIABLE = "REALISMO_DATA"


def data_dir() -> Path:
    """The server's data directory; read at every request, so that a test can point it at a temporary folder."""
    return load_settings().data


def write_atomically(path: Path, data: bytes) -> None:
    """A reader (or a second server sharing the folder) sees the old file or the new one, never half."""
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f"{path.name}.{uuid.uuid4().hex}.tmp")
    temporary.write_bytes(data)
    os.replace(temporary, path)
