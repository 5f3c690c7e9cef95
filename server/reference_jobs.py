"""The SSAO reference's disk cache and the worker process that fills it.

A reference takes seconds of numpy, so it is never computed on the request path:
one spawned worker process computes one reference at a time (others queue), a
second request for a reference being computed joins that job, and the worker
reports the fraction done through a small file beside the cache entry.

The cache is `$REALISMO_DATA/ssao-reference/` (default `<repo>/data/`), one entry
per key: `<key>.png`, and `<key>.json` with how long it took (written last, so it
marks a complete entry). The key is a content hash of everything the image depends
on, so an entry never goes stale: a changed scene file or algorithm is another key.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import os
import threading
import time
import uuid
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import asdict, dataclass
from pathlib import Path

from server.ambient_occlusion import ALGORITHM_VERSION, RAYS, SCENE_FILE, reference_image, scene_from_json
from server.png import encode_png

ROOT = Path(__file__).resolve().parent.parent
DATA_VARIABLE = "REALISMO_DATA"


def data_dir() -> Path:
    """The server's data directory; read at every request, so that a test can point it at a temporary folder."""
    return Path(os.environ.get(DATA_VARIABLE) or ROOT / "data")


def cache_dir() -> Path:
    return data_dir() / "ssao-reference"


def _rounded(value: float) -> float:
    return round(value, 5) + 0.0  # + 0.0 turns −0.0 into 0.0: one camera, one key


@dataclass(frozen=True)
class ReferenceRequest:
    """One reference image: the page's camera matrices (column-major), its size and radius.
    Built by `rounded`, so that the image computed is exactly the one its key names."""

    view: tuple[float, ...]
    projection: tuple[float, ...]
    width: int
    height: int
    radius: float
    rays: int = RAYS

    @classmethod
    def rounded(cls, view: list[float], projection: list[float], width: int, height: int, radius: float) -> ReferenceRequest:
        return cls(tuple(map(_rounded, view)), tuple(map(_rounded, projection)), width, height, _rounded(radius))

    def key(self, scene: bytes) -> str:
        parameters = json.dumps({**asdict(self), "version": ALGORITHM_VERSION}, sort_keys=True)
        return hashlib.sha256(hashlib.sha256(scene).digest() + parameters.encode()).hexdigest()


def image_path(directory: Path, key: str) -> Path:
    return directory / f"{key}.png"


def _record_path(directory: Path, key: str) -> Path:
    return directory / f"{key}.json"


def _progress_path(directory: Path, key: str) -> Path:
    return directory / f"{key}.progress"


def write_atomically(path: Path, data: bytes) -> None:
    """A reader (or a second server sharing the folder) sees the old file or the new one, never half."""
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f"{path.name}.{uuid.uuid4().hex}.tmp")
    temporary.write_bytes(data)
    os.replace(temporary, path)


def _read_json(path: Path) -> dict | float | None:
    try:
        return json.loads(path.read_bytes())
    except (OSError, ValueError):
        return None


def compute(directory: Path, key: str, scene: bytes, request: ReferenceRequest) -> None:
    """The worker's job: the reference for `request`, into the cache entry `key`."""
    progress = _progress_path(directory, key)
    write_atomically(progress, b"0")
    start = time.perf_counter()
    image = reference_image(
        scene_from_json(scene), request.view, request.projection, request.width, request.height, request.radius,
        request.rays, progress=lambda done: write_atomically(progress, f"{done:.4f}".encode()),
    )
    seconds = round(time.perf_counter() - start, 3)
    write_atomically(image_path(directory, key), encode_png(image))
    write_atomically(_record_path(directory, key), json.dumps({**asdict(request), "seconds": seconds}).encode())
    progress.unlink(missing_ok=True)


class ReferenceJobs:
    """The jobs of one app: a worker process started at the first uncached request and
    shut down with the app. Thread-safe: the sync routes run in a thread pool."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._executor: ProcessPoolExecutor | None = None
        self._jobs: dict[str, Future] = {}

    def status(self, request: ReferenceRequest) -> dict:
        """The reference's state, starting its job when it is neither cached nor under way."""
        scene = SCENE_FILE.read_bytes()  # read each time: an edited scene is another key
        key = request.key(scene)
        directory = cache_dir()
        answer = {"key": key, "width": request.width, "height": request.height, "radius": request.radius,
                  "rays": request.rays}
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
                return {**answer, "status": "done", "progress": 1.0, "image": f"/api/ssao/reference/{key}.png",
                        "seconds": record["seconds"]}
            if job is None:
                _progress_path(directory, key).unlink(missing_ok=True)  # left by a worker that died
                try:
                    self._jobs[key] = self._submit(directory, key, scene, request)
                except (OSError, RuntimeError) as error:  # no worker process could start
                    return {**answer, "status": "failed", "progress": 0.0, "detail": f"{type(error).__name__}: {error}"}
            progress = _read_json(_progress_path(directory, key))
            if isinstance(progress, float | int):
                return {**answer, "status": "computing", "progress": float(progress)}
            return {**answer, "status": "queued", "progress": 0.0}

    def _submit(self, directory: Path, key: str, scene: bytes, request: ReferenceRequest) -> Future:
        try:
            return self._pool().submit(compute, directory, key, scene, request)
        except BrokenProcessPool:  # the worker died (killed, out of memory): start a new one
            self._reset()
            return self._pool().submit(compute, directory, key, scene, request)

    def _pool(self) -> ProcessPoolExecutor:
        if self._executor is None:
            # spawn, not fork: the server's threads and event loop must not be copied into the worker.
            self._executor = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn"))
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
