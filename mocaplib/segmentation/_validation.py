"""Input checks shared by the segmentation methods and the metrics (one rule set, one wording)."""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from ..errors import InputError

__all__ = ["check_frames", "check_integer", "check_real", "check_choice", "check_flag", "check_whole_numbers", "check_labels"]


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


def check_integer(value: Any, name: str, *, minimum: int | None = None, maximum: int | None = None) -> int:
    """``value`` as a Python int, or :class:`~mocaplib.errors.InputError`.

    Accepts Python and numpy integers only: a bool, a float (even ``150.0``), inf, NaN or a
    string is refused, as is a value outside ``minimum..maximum`` (inclusive bounds, ``None``:
    unbounded).
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise InputError(f"{name} must be an integer; got {value!r} ({type(value).__name__})")
    out = int(value)
    if minimum is not None and out < minimum:
        raise InputError(f"{name} must be at least {minimum}; got {out}")
    if maximum is not None and out > maximum:
        raise InputError(f"{name} must be at most {maximum}; got {out}")
    return out


def check_real(
    value: Any,
    name: str,
    *,
    minimum: float | None = None,
    maximum: float | None = None,
    strict_minimum: bool = False,
    strict_maximum: bool = False,
) -> float:
    """``value`` as a finite Python float, or :class:`~mocaplib.errors.InputError`.

    Accepts Python and numpy real numbers (not bools, strings or complex numbers); NaN and
    +-inf are refused, as is a value outside the bounds (``strict_*``: the bound itself is
    excluded).
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise InputError(f"{name} must be a real number; got {value!r} ({type(value).__name__})")
    out = float(value)
    if not np.isfinite(out):
        raise InputError(f"{name} must be a finite number; got {value!r}")
    if minimum is not None and (out <= minimum if strict_minimum else out < minimum):
        raise InputError(f"{name} must be {'>' if strict_minimum else '>='} {minimum:g}; got {value!r}")
    if maximum is not None and (out >= maximum if strict_maximum else out > maximum):
        raise InputError(f"{name} must be {'<' if strict_maximum else '<='} {maximum:g}; got {value!r}")
    return out


def check_choice(value: Any, name: str, choices: tuple[str, ...] | list[str] | dict) -> str:
    """``value`` if it is one of the strings ``choices``, else :class:`~mocaplib.errors.InputError`
    (also for unhashable values such as lists, which a plain ``in dict`` test would raise on)."""
    options = tuple(choices)
    if not isinstance(value, str) or value not in options:
        raise InputError(f"{name} must be one of {', '.join(map(repr, options))}; got {value!r}")
    return value


def check_flag(value: Any, name: str) -> bool:
    """``value`` if it is a bool (Python or numpy), else :class:`~mocaplib.errors.InputError`."""
    if not isinstance(value, (bool, np.bool_)):
        raise InputError(f"{name} must be True or False; got {value!r}")
    return bool(value)


#: Largest magnitude accepted for a frame number (float64 holds every integer up to 2**53
#: exactly; beyond int64 a conversion would wrap).
MAX_WHOLE = 2**53


def check_whole_numbers(values: Any, name: str) -> np.ndarray:
    """``values`` (a number or a 1-D sequence) as a 1-D int64 array, or
    :class:`~mocaplib.errors.InputError`: bools, strings, NaN, inf, fractions such as 2.5, values
    beyond ``2**53`` in magnitude and arrays of more than one dimension are refused (nothing is
    silently truncated or wrapped)."""
    try:
        arr = np.asarray(values)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be whole numbers; got {values!r}") from None
    if arr.ndim > 1:
        raise InputError(f"{name} must be a 1-D sequence of whole numbers; got an array of shape {arr.shape}")
    arr = arr.ravel()
    if arr.size == 0:
        return np.zeros(0, dtype=np.int64)
    if arr.dtype == bool or not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise InputError(f"{name} must be whole numbers; got {arr.tolist()} (dtype {arr.dtype})")
    if np.issubdtype(arr.dtype, np.floating):
        if not np.all(np.isfinite(arr)) or np.any(arr != np.round(arr)):
            raise InputError(f"{name} must be whole numbers; got {arr.tolist()}")
    if np.any(arr > MAX_WHOLE) or np.any(arr < -MAX_WHOLE):
        raise InputError(f"{name} must be whole numbers of at most 2**53 in magnitude; got {arr.tolist()}")
    return arr.astype(np.int64)


def check_labels(labels: Any, name: str = "labels") -> np.ndarray:
    """``labels`` as a 1-D array of per-frame classes (numbers or strings; may be empty), or
    :class:`~mocaplib.errors.InputError` for other shapes, object arrays, NaN or inf."""
    try:
        arr = np.asarray(labels)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a 1-D array of frame labels; got {type(labels).__name__}") from None
    if arr.ndim != 1:
        raise InputError(f"{name} must be a 1-D array of frame labels; got shape {arr.shape}")
    if arr.dtype == object or np.iscomplexobj(arr):
        raise InputError(f"{name} must hold numbers or strings of one kind (a class per frame); got dtype {arr.dtype}")
    if np.issubdtype(arr.dtype, np.floating) and not np.all(np.isfinite(arr)):
        raise InputError(f"{name} holds NaN or inf; expected a class (number or string) for every frame")
    return arr
