"""Independent computations spread over the machine's cores, in order, reproducibly.

:func:`parallel_map` runs ``function(item)`` for every item with joblib's process pool and
returns the results in the order of the items. Each task is a pure function of its item, and
every worker inherits the parent's environment (one thread per numeric library under ``make``
and the tests), so the results are the same bytes whatever the number of workers; only the wall
time changes. The number of workers is ``$MOCAPLIB_JOBS`` if set, else the number of cores;
``MOCAPLIB_JOBS=1`` runs everything in this process.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

from .errors import InputError
from .progress import progress

__all__ = ["parallel_map", "n_workers"]

T = TypeVar("T")


def n_workers(n_jobs: int | None = None) -> int:
    """Workers to use: ``n_jobs`` if given, else ``$MOCAPLIB_JOBS``, else the number of cores."""
    if n_jobs is None:
        setting = os.environ.get("MOCAPLIB_JOBS", "")
        if setting:
            if not (setting.isascii() and setting.isdigit() and int(setting) >= 1):
                raise InputError(f"MOCAPLIB_JOBS must be a whole number >= 1, got {setting!r}")
            n_jobs = int(setting)
        else:
            n_jobs = os.cpu_count() or 1
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, int) or n_jobs < 1:
        raise InputError(f"n_jobs must be a whole number >= 1, got {n_jobs!r}")
    return n_jobs


def parallel_map(function: Callable[[Any], T], items: Sequence[Any], *, n_jobs: int | None = None, desc: str = "") -> list[T]:
    """``[function(item) for item in items]``, over :func:`n_workers` processes (see the module docstring)."""
    items = list(items)
    workers = min(n_workers(n_jobs), len(items))
    if workers <= 1:
        return [function(item) for item in progress(items, desc=desc, total=len(items))]
    from joblib import Parallel, delayed

    results = Parallel(n_jobs=workers, return_as="generator")(delayed(function)(item) for item in items)
    return list(progress(results, desc=desc, total=len(items)))
