"""Speed and memory of the cut metrics on many cuts: sorted search against all pairs.

:func:`mocaplib.evaluation.hausdorff` and :func:`mocaplib.evaluation.covering` use sorted search
(``numpy.searchsorted``, O(n log n) time, O(n) memory). For comparison the script also times the
all-pairs formulations they replaced, written out below: a pairwise distance matrix for the
Hausdorff distance (O(m k) memory: 20,000 x 20,000 cuts need several GiB) and a Python double loop
over segment pairs for the covering (O(m k) time). Both give the same numbers (checked here and in
``tests/test_evaluation.py``).

Prints wall times (median of ``--repeats`` runs, ``time.perf_counter``) and peak traced memory
(``tracemalloc``; numpy reports its buffers to it). The all-pairs versions are run only up to
``--pairs-max`` cuts (default 5,000: the double loop takes minutes and the matrix gigabytes at
20,000); above that their time is extrapolated as ``t(N) * (n / N)**2`` and marked so.
Run: ``.venv/bin/python benchmarks/bench_metrics.py [--sizes 2000 5000 20000] [--pairs-max 20000]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
import tracemalloc

import numpy as np

from mocaplib.evaluation import covering, hausdorff


def hausdorff_all_pairs(a: np.ndarray, b: np.ndarray) -> float:
    """The pairwise-matrix formulation (what the sorted search replaced)."""
    dist = np.abs(a[:, None] - b[None, :]).astype(float)
    return float(max(dist.min(axis=0).max(), dist.min(axis=1).max()))


def covering_all_pairs(true: np.ndarray, found: np.ndarray, n: int) -> float:
    """The double loop over segment pairs (what the sorted search replaced)."""

    def segments(cuts: np.ndarray) -> list[tuple[int, int]]:
        ends = np.append(cuts, n)
        return list(zip(np.concatenate(([1], cuts + 1)).tolist(), ends.tolist()))

    found_segments = segments(found)
    total = 0.0
    for a0, a1 in segments(true):
        best = 0.0
        for b0, b1 in found_segments:
            inter = min(a1, b1) - max(a0, b0) + 1
            if inter > 0:
                best = max(best, inter / (max(a1, b1) - min(a0, b0) + 1))
        total += (a1 - a0 + 1) * best
    return total / n


def measure(function, repeats: int) -> tuple[float, float, object]:
    """(median seconds, peak traced MiB of one run, result)."""
    tracemalloc.start()
    result = function()
    peak = tracemalloc.get_traced_memory()[1] / 2**20
    tracemalloc.stop()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), peak, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[2000, 5000, 20000], help="numbers of cuts per set")
    parser.add_argument("--pairs-max", type=int, default=5000, help="largest size at which the all-pairs versions run")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, numpy {np.__version__}")
    rng = np.random.default_rng(0)
    reference: dict[str, tuple[int, float]] = {}
    for size in args.sizes:
        n = 60 * size  # a cut every 60 frames on average (0.5 s at 120 fps)
        a = np.sort(rng.choice(np.arange(1, n), size=size, replace=False))
        b = np.sort(rng.choice(np.arange(1, n), size=size, replace=False))
        rows = [
            ("hausdorff", lambda: hausdorff(a, b), lambda: hausdorff_all_pairs(a, b)),
            ("covering", lambda: covering(a, b, n), lambda: covering_all_pairs(a, b, n)),
        ]
        for name, fast, pairs in rows:
            t_fast, mem_fast, value = measure(fast, args.repeats)
            line = f"{name:9s} {size:6d} x {size:6d} cuts: sorted search {t_fast * 1e3:9.2f} ms, peak {mem_fast:8.2f} MiB"
            if size <= args.pairs_max:
                t_pairs, mem_pairs, value_pairs = measure(pairs, 1 if name == "covering" else args.repeats)
                assert value_pairs == value, (name, size, value_pairs, value)
                reference[name] = (size, t_pairs)
                line += f" | all pairs {t_pairs * 1e3:11.2f} ms, peak {mem_pairs:9.2f} MiB (same value)"
            elif name in reference:
                size0, t0 = reference[name]
                t_est = t0 * (size / size0) ** 2
                mem_est = 8 * 2 * size * size / 2**20 if name == "hausdorff" else float("nan")
                line += f" | all pairs ~{t_est * 1e3:10.0f} ms extrapolated from {size0} cuts"
                if name == "hausdorff":
                    line += f", matrix alone ~{mem_est:,.0f} MiB"
            print(line)


if __name__ == "__main__":
    main()
