"""The command line with ``--method gmm`` (thesis chapter 4), on a short subject-02 trial."""

from __future__ import annotations

import json

import numpy as np
import pytest

import mocaplib
from mocaplib.cli import METHODS, main
from mocaplib.segmentation.gmm import segment_gmm

TRIAL = "02_04"  # 483 frames: quick fits


@pytest.fixture(scope="module")
def motion():
    return mocaplib.load_trial(TRIAL)


@pytest.fixture(scope="module")
def angles(motion):
    return mocaplib.joint_angles(motion)


def _run(tmp_path, *options):
    out = tmp_path / "out"
    status = main(["segment", TRIAL, "--method", "gmm", "-o", str(out), *options])
    doc = json.loads((out / "segments.json").read_text()) if status == 0 else None
    return status, out, doc


def test_gmm_is_registered():
    assert "gmm" in METHODS


def test_gmm_with_given_k_writes_the_library_cuts(tmp_path, angles, motion):
    status, out, doc = _run(tmp_path, "--gmm-components", "4", "--gmm-seed", "2", "--gmm-min-duration", "20")
    assert status == 0
    expected = segment_gmm(angles, 4, random_state=2, min_duration=20, constant_columns="drop")
    assert expected.n_cuts >= 1
    assert doc["cuts"] == expected.cuts.tolist()
    params = doc["parameters"]
    assert params["method"] == "gmm" and params["n_components"] == 4 and params["selection"] == "given"
    assert params["raw_cuts"] == expected.raw_cuts.tolist() and params["n_raw_cuts"] == expected.n_raw_cuts
    assert params["min_duration"] == 20 and params["random_state"] == 2 and params["reg_covar"] == 1e-6
    assert params["columns_used"] == expected.columns.tolist()
    files = sorted(out.glob("seg_*.amc"))
    assert len(files) == expected.n_cuts + 1
    first = mocaplib.read_amc(files[0], motion.skeleton)
    np.testing.assert_array_equal(first.values, motion.values[: expected.cuts[0]])


def test_gmm_listing_exports_the_accumulated_cuts(tmp_path, angles):
    status, _, doc = _run(tmp_path, "--gmm-components", "listing")
    assert status == 0
    expected = segment_gmm(angles, "listing", constant_columns="drop")
    assert doc["cuts"] == np.unique(expected.listing_cuts).tolist()
    assert doc["parameters"]["selection"] == "listing" and doc["parameters"]["bic"] is None


def test_gmm_bic_default(tmp_path, angles):
    status, _, doc = _run(tmp_path, "--gmm-bic-range", "2", "3")
    assert status == 0
    params = doc["parameters"]
    assert params["selection"] == "bic" and params["candidates"] == [2, 3] and len(params["bic"]) == 2
    expected = segment_gmm(angles, None, bic_range=(2, 3), constant_columns="drop")
    assert params["n_components"] == expected.n_components and doc["cuts"] == expected.cuts.tolist()


@pytest.mark.parametrize(
    "options, fragment",
    [
        (["--gmm-components", "0"], "expected an integer K >= 1, 'bic' or 'listing'"),
        (["--gmm-components", "many"], "expected an integer K >= 1, 'bic' or 'listing'"),
        (["--gmm-seed", "-1"], "argument --gmm-seed"),
        (["--gmm-reg-covar", "0"], "argument --gmm-reg-covar"),
        (["--gmm-reg-covar", "-1e-6"], "argument --gmm-reg-covar"),
        (["--gmm-covariance", "banded"], "invalid choice"),
    ],
)
def test_gmm_bad_option_is_a_one_line_usage_error(tmp_path, capsys, options, fragment):
    status, out, _ = _run(tmp_path, *options)
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1 and fragment in err and "Traceback" not in err
    assert not out.exists()


def test_gmm_k_above_the_number_of_frames_is_one_line(tmp_path, capsys):
    status, out, _ = _run(tmp_path, "--gmm-components", "100000")
    err = capsys.readouterr().err
    assert status == 1 and err.count("\n") == 1 and "n_components" in err
    assert not out.exists()
