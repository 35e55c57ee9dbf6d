"""Test-session settings shared by the unit tests and nbval (the notebooks' kernels inherit them).

* No network: ``MOCAPLIB_OFFLINE=1`` forbids downloads, so data come from the mirror only.
* Notebooks re-executed by nbval write their figures to a temporary folder, never over the
  committed ``figures/`` that the regression test compares against.
* Expensive results (:func:`mocaplib.cache.disk_cached`) are stored in a fresh temporary folder:
  each is computed once per test session and shared by the tests and the notebook kernels.
"""

import os
import tempfile

os.environ["MOCAPLIB_OFFLINE"] = "1"
os.environ.setdefault("MOCAPLIB_FIGURES", tempfile.mkdtemp(prefix="mocaplib-figures-"))
os.environ.setdefault("MOCAPLIB_RESULT_CACHE", tempfile.mkdtemp(prefix="mocaplib-results-"))
os.environ["MOCAPLIB_PROGRESS"] = "0"  # no progress bars in recorded notebook outputs
os.environ.setdefault("MPLBACKEND", "Agg")
