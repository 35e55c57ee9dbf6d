"""Independent computations over the cores: same results, in order, whatever the workers."""

from __future__ import annotations

import pytest

from mocaplib.errors import InputError
from mocaplib.parallel import n_workers, parallel_map


def _square(x: int) -> int:
    return x * x


def test_results_in_order_and_equal_for_any_number_of_workers():
    items = list(range(7))
    assert parallel_map(_square, items, n_jobs=1) == parallel_map(_square, items, n_jobs=2) == [x * x for x in items]
    assert parallel_map(_square, [], n_jobs=2) == []


def test_workers_from_the_environment(monkeypatch):
    monkeypatch.setenv("MOCAPLIB_JOBS", "3")
    assert n_workers() == 3 and n_workers(1) == 1
    for bad in ("0", "two", "-1", "1.5"):
        monkeypatch.setenv("MOCAPLIB_JOBS", bad)
        with pytest.raises(InputError, match="MOCAPLIB_JOBS"):
            n_workers()
    with pytest.raises(InputError, match="n_jobs"):
        n_workers(0)
