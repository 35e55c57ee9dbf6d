"""What produced a result: versions of the numeric stack, the project's commit, the running time.

Every notebook ends with :func:`show_versions`. Its output changes from run to run (the commit,
the seconds), so that cell is tagged ``volatile``: :mod:`mocaplib.reproduce` clears its output
before the notebook is saved and tags it ``nbval-ignore-output``, so nbval runs it and compares
nothing.
"""

from __future__ import annotations

import importlib.metadata
import platform
import subprocess
import time
from pathlib import Path

__all__ = ["versions", "show_versions", "elapsed_seconds", "VOLATILE_TAG"]

#: Tag of notebook cells whose output changes between runs (timings, commit): cleared on save.
VOLATILE_TAG = "volatile"

#: Packages whose versions are reported.
PACKAGES = ("numpy", "scipy", "scikit-learn", "pandas", "matplotlib", "ruptures", "mocap-segmentation-replication")

# Set when mocaplib is first imported: in a notebook, the start of its first code cell.
_STARTED = time.perf_counter()


def elapsed_seconds() -> float:
    """Seconds since ``mocaplib`` was first imported in this process."""
    return time.perf_counter() - _STARTED


def _git_commit() -> str:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=Path(__file__).resolve().parent, capture_output=True, text=True, timeout=5
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown (git not available)"
    if out.returncode != 0:
        return "unknown (not a git checkout)"
    dirty = subprocess.run(["git", "status", "--porcelain"], cwd=Path(__file__).resolve().parent, capture_output=True, text=True, timeout=5)
    return out.stdout.strip() + (" (with uncommitted changes)" if dirty.stdout.strip() else "")


def versions() -> dict[str, str]:
    """Python, the numeric packages, this package and the git commit (``"unknown"`` outside a checkout)."""
    found = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            found[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            found[name] = "not installed"
    found["git commit"] = _git_commit()
    return found


def show_versions() -> None:
    """Print :func:`versions` and the running time since ``mocaplib`` was imported."""
    for name, version in versions().items():
        print(f"{name:<32} {version}")
    print(f"{'running time of this notebook':<32} {elapsed_seconds():.1f} s")
