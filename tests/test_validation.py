"""The one input validator the segmentation methods share."""

import numpy as np
import pytest

from mocaplib.errors import InputError
from mocaplib.segmentation._validation import check_frames
from mocaplib.segmentation.classification import segment_error_change
from mocaplib.segmentation.gmm import segment_gmm
from mocaplib.segmentation.pca import segment_pca
from mocaplib.segmentation.ppca import segment_ppca


def test_accepts_integers_and_lists_as_float():
    A = check_frames([[1, 2], [3, 4]])
    assert A.dtype == np.float64 and A.tolist() == [[1.0, 2.0], [3.0, 4.0]]


def test_float_input_is_not_copied():
    X = np.zeros((3, 2))
    assert check_frames(X) is X


@pytest.mark.parametrize(
    "X, kwargs, message",
    [
        (np.zeros(5), {}, r"2-D array \(frames x features\); got an array of shape \(5,\)"),
        (np.zeros((3, 2), dtype=complex), {}, "real numbers; got dtype complex128"),
        (np.zeros((3, 2), dtype=bool), {}, "real numbers; got dtype bool"),
        (np.array([["a", "b"]]), {}, "real numbers"),
        (np.zeros((1, 3)), {"min_frames": 2}, r"at least 2 frame\(s\) and 1 feature\(s\); got shape \(1, 3\)"),
        (np.zeros((4, 1)), {"min_dims": 2}, r"at least 1 frame\(s\) and 2 feature\(s\)"),
        (np.zeros((0, 3)), {}, "at least 1 frame"),
        ([[1.0, 2.0], [3.0]], {}, "frames x features array of real numbers; got list"),
    ],
)
def test_rejects_with_a_message_saying_what_was_expected(X, kwargs, message):
    with pytest.raises(InputError, match=message):
        check_frames(X, **kwargs)


def test_names_the_first_non_finite_entry():
    X = np.zeros((10, 3))
    X[6, 2] = np.inf
    X[8, 0] = np.nan
    with pytest.raises(InputError, match=r"2 NaN/inf value\(s\) \(first at frame 7, column 2\)"):
        check_frames(X)


@pytest.mark.parametrize(
    "method",
    [
        lambda X: segment_pca(X),
        lambda X: segment_gmm(X, 2),
        lambda X: segment_error_change(X),
        lambda X: segment_ppca(X),
    ],
    ids=["pca", "gmm", "classification", "ppca"],
)
def test_every_method_reports_bad_frames_the_same_way(method):
    X = np.random.default_rng(0).standard_normal((600, 4))
    X[99, 1] = np.nan
    with pytest.raises(InputError, match=r"first at frame 100, column 1"):
        method(X)
