"""Input checks shared by the segmentation methods (one rule set, one wording)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError

__all__ = ["check_frames"]


def check_frames(X: Any, *, min_frames: int = 1, min_dims: int = 1) -> np.ndarray:
    """``X`` as a float ``frames x features`` array, or :class:`~mocaplib.errors.InputError`.

    Parameters
    ----------
    X
        Array-like of real numbers, one row per frame.
    min_frames, min_dims
        The fewest frames and features the method can work with.

    Returns
    -------
    numpy.ndarray
        ``X`` as float64 (not copied when it already is).

    Raises
    ------
    InputError
        When ``X`` is not 2-D, not real-valued, too small, or holds NaN or inf; the message names
        the first non-finite entry (1-based frame, 0-based column).
    """
    try:
        A = np.asarray(X)
    except (TypeError, ValueError) as exc:  # ragged nested sequences
        raise InputError(f"X must be a frames x features array of real numbers; got {type(X).__name__} ({exc})") from None
    if A.ndim != 2:
        raise InputError(f"X must be a 2-D array (frames x features); got an array of shape {A.shape}")
    if A.dtype == bool or not np.issubdtype(A.dtype, np.number) or np.iscomplexobj(A):
        raise InputError(f"X must hold real numbers; got dtype {A.dtype}")
    if A.shape[0] < min_frames or A.shape[1] < min_dims:
        raise InputError(f"X must have at least {min_frames} frame(s) and {min_dims} feature(s); got shape {A.shape}")
    A = A.astype(float, copy=False)
    bad = ~np.isfinite(A)
    if bad.any():
        rows, cols = np.nonzero(bad)
        raise InputError(
            f"X holds {int(bad.sum())} NaN/inf value(s) (first at frame {rows[0] + 1}, column {cols[0]}); "
            "expected finite values"
        )
    return A
