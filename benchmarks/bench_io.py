"""Reading speed of ASF/AMC and forward kinematics on real CMU files.

Prints the median of repeated runs (wall time, ``time.perf_counter``) and the throughput.
Run: ``.venv/bin/python benchmarks/bench_io.py`` (or ``make benchmark``).
"""

from __future__ import annotations

import os
import platform
import statistics
import tempfile
import time
from pathlib import Path

import mocaplib
from mocaplib.data import locate


def median_time(function, repeats: int = 7) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    asf = locate("86/86.asf")
    skeleton = mocaplib.read_asf(asf)
    print(f"read_asf 86.asf ({asf.stat().st_size / 1e3:.1f} kB): {median_time(lambda: mocaplib.read_asf(asf)) * 1e3:.2f} ms")
    for trial in ("86_01", "86_10"):
        path = locate(trial)
        megabytes = path.stat().st_size / 1e6
        seconds = median_time(lambda: mocaplib.read_amc(path, skeleton))
        motion = mocaplib.read_amc(path, skeleton)
        print(f"read_amc {trial} ({megabytes:.2f} MB, {motion.n_frames} frames): {seconds:.3f} s = {megabytes / seconds:.1f} MB/s")
        with tempfile.TemporaryDirectory() as folder:
            # a non-ASCII byte anywhere (here 0x85, '...' in cp1252, in a comment) makes the reader
            # split lines by its general rule and check the text for control characters
            careful = Path(folder) / f"{trial}.amc"
            careful.write_bytes(b"# \x85\r\n" + path.read_bytes())
            slow = median_time(lambda: mocaplib.read_amc(careful, skeleton), repeats=3)
            print(f"read_amc {trial} with a non-ASCII comment (careful path): {slow:.3f} s")
        fk = median_time(lambda: mocaplib.forward_kinematics(motion), repeats=3)
        print(f"forward_kinematics {trial}: {fk:.3f} s = {motion.n_frames / fk:,.0f} frames/s")
        with tempfile.TemporaryDirectory() as folder:
            out = Path(folder) / "out.amc"
            print(f"write_amc {trial}: {median_time(lambda: mocaplib.write_amc(out, motion), repeats=3):.3f} s")


if __name__ == "__main__":
    main()
