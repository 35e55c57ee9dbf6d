"""Human labels of subject 86, including the explicit handling of the 86_04 typo."""

from __future__ import annotations

import numpy as np
import pytest

import mocaplib
from mocaplib import InputError, MocapFormatError
from mocaplib.labels import _segments, parse_zhou_labels
from mocaplib.data import locate


def test_86_01_segments():
    labels = mocaplib.load_labels("86_01")
    assert [s.label for s in labels.segments] == ["walk", "jump", "walk", "punch", "walk", "leg_kick", "punch"]
    assert labels.cuts.tolist() == [550, 1150, 1980, 2500, 3200, 4065]
    assert labels.segments[0].first == 1 and labels.segments[1].first == 551
    assert labels.segments[1].window == (1100, 1200)
    assert labels.n_frames == mocaplib.load_trial("86_01").n_frames
    assert labels.behaviours == ("walk", "jump", "punch", "leg_kick")
    classes = labels.frame_classes()
    assert classes.shape == (4579,) and classes[0] == 0 and classes[600] == 1 and classes[-1] == 2


@pytest.mark.parametrize("trial", ["86_01", "86_09", "86_10", "86_11", "86_14"])
def test_labels_cover_each_mirrored_trial(trial):
    for source in ("zhou", "krueger", "time2state"):
        assert mocaplib.load_labels(trial, source).n_frames == mocaplib.load_trial(trial).n_frames


def test_86_04_typo_is_corrected_explicitly():
    labels = mocaplib.load_labels("86_04")
    assert labels.segments[4].last == 5052 and labels.segments[4].window == (5052, 5092)
    assert len(labels.corrections) == 1 and "86_04 row 5" in labels.corrections[0]
    # the same triple as the Krueger file, which carries the fix itself
    assert mocaplib.load_labels("86_04", "krueger").segments[4] == labels.segments[4]
    assert mocaplib.load_labels("86_04", "krueger").corrections == ()


def test_86_04_raw_row_is_rejected_without_the_correction():
    path = locate("labels/cmu86_zhou_haca.txt")
    rows = parse_zhou_labels(path)["86_04"]
    assert rows[4][:4] == ("walk", 4060, 5050, 5090)
    with pytest.raises(MocapFormatError, match=r"86_04 row 5: segment end 5050 / window start 4060 must come after the previous end 4074"):
        _segments(rows, "86_04", str(path), corrections={})


def test_zhou_and_krueger_agree_elsewhere():
    for k in range(1, 15):
        trial = f"86_{k:02d}"
        zhou = mocaplib.load_labels(trial)
        krueger = mocaplib.load_labels(trial, "krueger")
        assert [s.last for s in zhou.segments] == [s.last for s in krueger.segments]
        assert [s.label for s in zhou.segments] == [s.label for s in krueger.segments]


def test_time2state_ends_are_read_as_last_frames():
    labels = mocaplib.load_labels("86_01", "time2state")
    assert labels.cuts.tolist() == [588, 1200, 2006, 2530, 3282, 4048]
    assert labels.segments[0].label == labels.segments[2].label == "state0"


def test_unknown_trial_and_source():
    with pytest.raises(InputError, match="86_99"):
        mocaplib.load_labels("86_99")
    with pytest.raises(InputError, match="86_04"):
        mocaplib.load_labels("86_04", "time2state")
    with pytest.raises(InputError, match="unknown label source"):
        mocaplib.load_labels("86_01", "nobody")


@pytest.mark.parametrize("source", ["zhou", "krueger", "time2state"])
@pytest.mark.parametrize("trial", ["02_01", 8609, "8609", "86_x1", "86-01"])
def test_a_trial_without_labels_is_a_typed_error_that_says_what_is_expected(trial, source):
    with pytest.raises(InputError, match=r"86_01|trial id such as"):
        mocaplib.load_labels(trial, source)


def test_malformed_label_file(tmp_path):
    path = tmp_path / "labels.txt"
    path.write_text("86 01\nwalk 500 550\n")
    with pytest.raises(MocapFormatError, match=r"line 2: expected 'label a b c'"):
        parse_zhou_labels(path)
    path.write_text("walk 1 2 3\n")
    with pytest.raises(MocapFormatError, match=r"line 1: expected a trial header"):
        parse_zhou_labels(path)
    path.write_text("86 01\nwalk 1 x 3\n")
    with pytest.raises(MocapFormatError, match=r"line 2: expected three integer frames"):
        parse_zhou_labels(path)
