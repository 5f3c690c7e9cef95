"""The ray-traced references' disk cache and the worker process that fills it.

A reference is a lesson's ground truth for the page's view, computed on the server:
SSAO's accessibility (server/references/ambient_occlusion.py) and shadow mapping's area-light
visibility (server/references/area_light.py); each kind is a ReferenceRequest subclass
(server/references/kinds.py) with its own scene file, fields, algorithm version and
URL, and all share this queue, cache and worker.

A reference takes seconds of numpy, so it is never computed on the request path:
one spawned worker process computes one reference at a time (others queue), a
second request for a reference being computed joins that job, and the worker
reports the fraction done through a small file beside the cache entry. At most
MAX_PENDING references wait or compute at once: beyond that a new one is refused
(Busy) rather than queued for minutes. The worker watches the server's pid and ends
when the server does, even killed by SIGKILL.

The cache is `$REALISMO_DATA/ssao-reference/` (default `<repo>/data/`; the name is
from when SSAO's was the only kind), one entry per key for every kind: `<key>.png`,
and `<key>.json` with how long it took (written last, so it marks a complete entry).
The key is a content hash of everything the image depends on, so an entry never goes
stale: a changed scene file or algorithm is another key; and two kinds never share
one: their scene files differ, and so do the fields their hashed text names.
The folder is kept under `$REALISMO_REFERENCE_CACHE_MB` megabytes (default 200) by
deleting the least recently used entries after each job; "used" is the record's
mtime, touched whenever an entry is found or served, so that servers sharing the
folder agree on it without an index of their own.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import threading
import time
from concurrent.futures import Executor, Future
from concurrent.futures.process import BrokenProcessPool
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import ClassVar, Self

import numpy as np

from server.records.storage import data_dir, write_atomically
from server.references.ray_scene import Progress
from server.site.png import encode_png
from server.site.settings import load_settings
from server.site.workers import start_workers

CACHE_VARIABLE = "REALISMO_REFERENCE_CACHE_MB"
# A page polls while its reference waits; past this many distinct references waiting,
# the last would wait minutes: better to say so and let the page ask again.
MAX_PENDING = 8
BUSY_RETRY_SECONDS = 5  # a slot frees when the running job ends: seconds to half a minute
KEY = re.compile(r"[0-9a-f]{64}")


def cache_dir() -> Path:
    return data_dir() / "ssao-reference"


def cache_limit() -> int:
    """The cache's size limit in bytes (REALISMO_REFERENCE_CACHE_MB); read at every job, like data_dir()."""
    return int(load_settings().reference_cache_mb * 1024 * 1024)


class Busy(Exception):
    """MAX_PENDING references are already waiting or computing: ask again in `retry_after` seconds."""

    def __init__(self, retry_after: int) -> None:
        super().__init__(f"{MAX_PENDING} references are pending")
        self.retry_after = retry_after


def _rounded(value: float) -> float:
    return round(value, 5) + 0.0  # + 0.0 turns −0.0 into 0.0: one camera, one key


@dataclass(frozen=True)
class ReferenceRequest:
    """One reference image: the page's camera matrices (column-major) and its size; each
    kind (a subclass) adds its own fields, named as its route's query parameters, and says
    how it is computed. Built by `rounded`, so that the image computed is exactly the one
    its key names."""

    kind: ClassVar[str]  # the lesson's slug: its route is /api/<kind>/reference
    scene_file: ClassVar[Path]  # read at every request: an edited scene is another key
    version: ClassVar[int]  # the algorithm's, part of the key

    view: tuple[float, ...]
    projection: tuple[float, ...]
    width: int
    height: int

    @classmethod
    def rounded(cls, view: list[float], projection: list[float], width: int, height: int, **numbers: float) -> Self:
        """The request with its camera and its own numbers (`numbers`, by name) rounded."""
        rounded = {name: _rounded(value) for name, value in numbers.items()}
        return cls(tuple(map(_rounded, view)), tuple(map(_rounded, projection)), width, height, **rounded)

    def key(self, scene: bytes) -> str:
        parameters = json.dumps({**asdict(self), "version": self.version}, sort_keys=True)
        return hashlib.sha256(hashlib.sha256(scene).digest() + parameters.encode()).hexdigest()

    def parameters(self) -> dict:
        """What the status answer repeats of the request: all but the camera."""
        return {field.name: getattr(self, field.name) for field in fields(self)
                if field.name not in ("view", "projection")}

    def image(self, scene: bytes, progress: Progress) -> np.ndarray:
        """The H×W×4 uint8 image the cache stores as PNG, for the scene file's bytes."""
        raise NotImplementedError


def image_path(directory: Path, key: str) -> Path:
    return directory / f"{key}.png"


def _record_path(directory: Path, key: str) -> Path:
    return directory / f"{key}.json"


def _progress_path(directory: Path, key: str) -> Path:
    return directory / f"{key}.progress"


def _read_json(path: Path) -> dict | float | None:
    try:
        return json.loads(path.read_bytes())
    except (OSError, ValueError):
        return None


def mark_used(directory: Path, key: str) -> None:
    """Makes the entry the most recently used (the eviction order)."""
    try:
        os.utime(_record_path(directory, key))
    except FileNotFoundError:  # evicted meanwhile, by this server or another sharing the folder
        pass


def evict(directory: Path, limit: int, keep: str) -> None:
    """Deletes the least recently used entries until the folder holds at most `limit` bytes.

    An entry is every file named after its key, leftovers of a killed worker included.
    `keep` (the entry just written) stays even when it alone is over the limit, or its
    page would never get it; so does an entry with a progress file, which a job, here
    or in another server sharing the folder, is writing.
    """
    entries: dict[str, list[tuple[Path, os.stat_result]]] = {}
    for path in directory.iterdir():
        name = path.name.split(".", 1)[0]
        try:
            stat = path.stat()
        except FileNotFoundError:  # another server evicted it meanwhile
            continue
        if KEY.fullmatch(name):
            entries.setdefault(name, []).append((path, stat))
    total = sum(stat.st_size for files in entries.values() for _, stat in files)
    for name in sorted(entries, key=lambda name: max(stat.st_mtime for _, stat in entries[name])):
        if total <= limit:
            break
        files = entries[name]
        if name == keep or any(path == _progress_path(directory, name) for path, _ in files):
            continue
        # The record first: without it the entry is no longer served, so a reader never gets half of one.
        for path, stat in sorted(files, key=lambda item: item[0] != _record_path(directory, name)):
            path.unlink(missing_ok=True)
            total -= stat.st_size


def compute(directory: Path, key: str, scene: bytes, request: ReferenceRequest, cache_bytes: int) -> None:
    """The worker's job: the reference for `request`, into the cache entry `key`; then
    the cache back under `cache_bytes`."""
    progress = _progress_path(directory, key)
    write_atomically(progress, b"0")
    start = time.perf_counter()
    image = request.image(scene, lambda done: write_atomically(progress, f"{done:.4f}".encode()))
    seconds = round(time.perf_counter() - start, 3)
    write_atomically(image_path(directory, key), encode_png(image))
    record = json.dumps({**asdict(request), "seconds": seconds}).encode()
    # Trimmed, counting the record, before the record makes the entry complete: whoever
    # is told "done" finds the folder already back under its limit.
    evict(directory, cache_bytes - len(record), keep=key)
    write_atomically(_record_path(directory, key), record)
    progress.unlink(missing_ok=True)


def start_worker() -> Executor:
    return start_workers(1)


class ReferenceJobs:
    """The jobs of one app: a worker process started at the first uncached request and
    shut down with the app. Thread-safe: the sync routes run in a thread pool."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._executor: Executor | None = None
        self._jobs: dict[str, Future] = {}

    def status(self, request: ReferenceRequest) -> dict:
        """The reference's state, starting its job when it is neither cached nor under way.
        Raises Busy instead when MAX_PENDING other jobs are."""
        scene = request.scene_file.read_bytes()  # read each time: an edited scene is another key
        key = request.key(scene)
        directory = cache_dir()
        answer = {"key": key, **request.parameters()}
        with self._lock:
            job = self._jobs.get(key)
            if job is not None and job.done():
                del self._jobs[key]  # reported once; the next request tries again
                failure = self._failure(job)
                if failure is not None:
                    return {**answer, "status": "failed", "progress": 0.0, "detail": failure}
                job = None
            record = _read_json(_record_path(directory, key))
            if isinstance(record, dict) and image_path(directory, key).is_file():
                mark_used(directory, key)
                return {**answer, "status": "done", "progress": 1.0,
                        "image": f"/api/{request.kind}/reference/{key}.png", "seconds": record["seconds"]}
            if job is None:
                if sum(not pending.done() for pending in self._jobs.values()) >= MAX_PENDING:
                    raise Busy(BUSY_RETRY_SECONDS)
                _progress_path(directory, key).unlink(missing_ok=True)  # left by a worker that died
                try:
                    self._jobs[key] = self._submit(directory, key, scene, request, cache_limit())
                except (OSError, RuntimeError) as error:  # no worker process could start
                    return {**answer, "status": "failed", "progress": 0.0, "detail": f"{type(error).__name__}: {error}"}
            progress = _read_json(_progress_path(directory, key))
            if isinstance(progress, float | int):
                return {**answer, "status": "computing", "progress": float(progress)}
            return {**answer, "status": "queued", "progress": 0.0}

    def _submit(self, directory: Path, key: str, scene: bytes, request: ReferenceRequest, cache_bytes: int) -> Future:
        try:
            return self._pool().submit(compute, directory, key, scene, request, cache_bytes)
        except BrokenProcessPool:  # the worker died (killed, out of memory): start a new one
            self._reset()
            return self._pool().submit(compute, directory, key, scene, request, cache_bytes)

    def _pool(self) -> Executor:
        if self._executor is None:
            self._executor = start_worker()
        return self._executor

    def _failure(self, job: Future) -> str | None:
        if job.cancelled():
            return "the job was dropped: its worker process stopped before running it"
        error = job.exception()
        if error is None:
            return None
        if isinstance(error, BrokenProcessPool):
            self._reset()
        return f"{type(error).__name__}: {error}"

    def _reset(self) -> None:
        if self._executor is not None:
            self._executor.shutdown(wait=False, cancel_futures=True)
        self._executor = None

    def shutdown(self) -> None:
        """At the app's shutdown: queued jobs are dropped, a running one finishes in its process."""
        with self._lock:
            self._reset()
            self._jobs.clear()
