"""Test-session settings shared by the unit tests and nbval (the notebooks' kernels inherit them).

* No network: ``MOCAPLIB_OFFLINE=1`` forbids downloads, so data come from the mirror only.
* Notebooks re-executed by nbval write their figures to a temporary folder, never over the
  committed ``figures/`` that the regression test compares against.
* Expensive results (:func:`mocaplib.cache.disk_cached`) are stored in a fresh temporary folder:
  each is computed once per test session and shared by the tests and the notebook kernels.
"""

import os
import tempfile

# One thread per numeric library, as `make` sets it (see the Makefile): set before numpy loads,
# and inherited by the notebook kernels.
for _variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

os.environ["MOCAPLIB_OFFLINE"] = "1"
os.environ.setdefault("MOCAPLIB_FIGURES", tempfile.mkdtemp(prefix="mocaplib-figures-"))
os.environ.setdefault("MOCAPLIB_RESULT_CACHE", tempfile.mkdtemp(prefix="mocaplib-results-"))
os.environ["MOCAPLIB_PROGRESS"] = "0"  # no progress bars in recorded notebook outputs
os.environ.setdefault("MPLBACKEND", "Agg")
