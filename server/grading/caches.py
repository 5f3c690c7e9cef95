"""The caches that a grader process's threads share (several graders run in one process):
each use holds a lock, so that no two threads change one at once nor compute its value twice.

`locked_cache` is functools.lru_cache with a lock around it (which alone keeps its
dictionary whole, but lets two threads that miss at once both compute: two pools of
comparing processes, say). `RecentImages` keeps the last images rendered by key.
"""

from __future__ import annotations

import functools
import threading
from collections import OrderedDict
from collections.abc import Callable
from typing import TypeVar

Result = TypeVar("Result")


def locked_cache(maxsize: int | None = None) -> Callable[[Callable[..., Result]], Callable[..., Result]]:
    """functools.lru_cache(maxsize), its every call under one lock."""
    def decorate(function: Callable[..., Result]) -> Callable[..., Result]:
        cached = functools.lru_cache(maxsize=maxsize)(function)
        lock = threading.Lock()

        @functools.wraps(function)
        def under_lock(*arguments):
            with lock:
                return cached(*arguments)

        return under_lock

    return decorate


class RecentImages:
    """The last `size` images rendered for configurations nobody lists (the hidden ones), by
    key, shared by the grader threads of a process: each use holds the lock."""

    def __init__(self, size: int):
        self.size = size
        self._images: OrderedDict[str, bytes] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: str) -> bytes | None:
        with self._lock:
            if key in self._images:
                self._images.move_to_end(key)
            return self._images.get(key)

    def put(self, key: str, image: bytes) -> None:
        with self._lock:
            self._images[key] = image
            self._images.move_to_end(key)
            while len(self._images) > self.size:
                self._images.popitem(last=False)
