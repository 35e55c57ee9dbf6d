"""AMC reading and writing, on the real CMU files and on small damaged copies of them."""

from __future__ import annotations

import re

import numpy as np
import pytest

import mocaplib
from mocaplib import MocapFormatError, read_amc, write_amc


@pytest.fixture(scope="module")
def three_frames(amc8601_path) -> str:
    """Header and first three frames of 86_01.amc, with CMU's original CRLF line ends."""
    text = amc8601_path.read_bytes().decode("latin-1")
    end = text.index("\r\n4\r\n")
    return text[: end + 2]


def write(tmp_path, text: str, name: str = "t.amc"):
    path = tmp_path / name
    path.write_bytes(text.encode("latin-1"))
    return path


def test_real_trial_has_expected_shape_and_values(skeleton86, amc8601_path):
    motion = read_amc(amc8601_path, skeleton86)
    assert motion.values.shape == (4579, 62)
    assert motion.channels[:7] == ("root.TX", "root.TY", "root.TZ", "root.RX", "root.RY", "root.RZ", "lowerback.rx")
    assert motion.fps == 120.0 and motion.angle_unit == "deg" and motion.first_frame == 1
    # first frame, as written in the file
    np.testing.assert_array_equal(motion.values[0, :6], [17.3866, 18.0959, 0.17894, -88.1261, -87.8338, 101.641])
    assert motion.values[-1, motion.channel_index("ltoes.rx")] == -17.8024


def test_every_mirrored_trial_matches_manifest_frame_count():
    for trial in ("86_01", "86_09", "86_10", "86_11", "86_14", "02_01", "02_05"):
        motion = mocaplib.load_trial(trial)
        assert motion.n_frames == mocaplib.data.manifest()[f"{trial[:2]}/{trial}.amc"].frames


def test_crlf_and_lf_give_the_same_values(tmp_path, skeleton86, three_frames):
    crlf = read_amc(write(tmp_path, three_frames, "crlf.amc"), skeleton86)
    lf = read_amc(write(tmp_path, three_frames.replace("\r\n", "\n"), "lf.amc"), skeleton86)
    assert crlf.n_frames == 3
    np.testing.assert_array_equal(crlf.values, lf.values)


def test_comments_and_blank_lines_are_accepted(tmp_path, skeleton86, three_frames):
    text = three_frames.replace("\r\n2\r\n", "\r\n\r\n# a comment\r\n   \r\n2\r\n")
    motion = read_amc(write(tmp_path, text), skeleton86)
    np.testing.assert_array_equal(motion.values, read_amc(write(tmp_path, three_frames, "ref.amc"), skeleton86).values)


def test_radians_header_is_recorded(tmp_path, skeleton86, three_frames):
    motion = read_amc(write(tmp_path, three_frames.replace(":DEGREES", ":RADIANS")), skeleton86)
    assert motion.angle_unit == "rad"


def test_radians_and_degrees_give_the_same_kinematics(tmp_path, skeleton86, three_frames):
    degrees = read_amc(write(tmp_path, three_frames, "d.amc"), skeleton86)
    values = degrees.values.copy()
    rotational = [i for i, c in enumerate(degrees.channels) if not c.startswith("root.T")]
    values[:, rotational] = np.deg2rad(values[:, rotational])
    radians = mocaplib.Motion(values=values, channels=degrees.channels, fps=120.0, skeleton=skeleton86, angle_unit="rad")
    path = write_amc(tmp_path / "r.amc", radians)
    assert ":RADIANS" in path.read_text()
    np.testing.assert_allclose(
        mocaplib.forward_kinematics(read_amc(path, skeleton86)).positions,
        mocaplib.forward_kinematics(degrees).positions,
        atol=1e-9,
    )


def test_write_then_read_gives_the_same_values(tmp_path, skeleton86):
    motion = mocaplib.load_trial("86_01")
    path = write_amc(tmp_path / "seg_2.amc", motion, frames=(551, 1150))
    back = read_amc(path, skeleton86)
    assert back.n_frames == 600 and back.first_frame == 1
    np.testing.assert_array_equal(back.values, motion.values[550:1150])
    assert back.channels == motion.channels
    assert not list(tmp_path.glob("*.part"))


def test_write_rejects_frames_outside_the_motion(tmp_path):
    with pytest.raises(mocaplib.InputError, match=r"expected 1 <= first <= last <= 173"):
        write_amc(tmp_path / "x.amc", mocaplib.load_trial("02_03"), frames=(0, 10))
    assert list(tmp_path.iterdir()) == []


def test_motion_frames_outside_the_motion(tmp_path):
    with pytest.raises(mocaplib.InputError, match=r"expected 1 <= first <= last <= 173"):
        mocaplib.load_trial("02_03").frames(170, 174)


# --- bad input: one test per case; each names the file and the line -------------------------


def assert_error(path, skeleton, line: int | None, pattern: str):
    with pytest.raises(MocapFormatError) as info:
        read_amc(path, skeleton)
    error = info.value
    assert isinstance(error, ValueError)
    assert error.path == str(path) and error.line == line
    assert str(path) in str(error)
    if line is not None:
        assert f"line {line}" in str(error)
    assert re.search(pattern, str(error)), str(error)


def line_of(text: str, needle: str, occurrence: int = 1) -> int:
    lines = text.splitlines()
    hits = [i + 1 for i, line in enumerate(lines) if line.strip() == needle or line.startswith(needle)]
    return hits[occurrence - 1]


def test_truncated_last_frame(tmp_path, skeleton86, three_frames):
    text = three_frames[: three_frames.rindex("lfemur")]  # third frame loses its last bones
    assert_error(write(tmp_path, text), skeleton86, line_of(text, "3"), r"frame 3 ends at the end of the file without lines for lfemur, ltibia")


def test_bone_line_with_wrong_number_of_values(tmp_path, skeleton86, three_frames):
    text = three_frames.replace("rradius 38.0297", "rradius 38.0297 1.0", 1)
    assert_error(write(tmp_path, text), skeleton86, line_of(text, "rradius"), r"'rradius' has 1 DOFs in the skeleton, found 2 values")


def test_bone_not_in_skeleton(tmp_path, skeleton86, three_frames):
    text = three_frames.replace("rthumb 3.9408", "rtail 3.9408", 1)
    assert_error(write(tmp_path, text), skeleton86, line_of(text, "rtail"), r"bone 'rtail' is not in skeleton")


def test_non_numeric_value(tmp_path, skeleton86, three_frames):
    lines = three_frames.split("\r\n")
    target = next(i for i, line in enumerate(lines) if line.startswith("head ") and i > 40)  # second frame
    lines[target] = "head 8.6 abc 1.1"
    text = "\r\n".join(lines)
    assert_error(write(tmp_path, text), skeleton86, target + 1, r"expected a number for bone 'head', found 'abc'")


def test_duplicated_frame(tmp_path, skeleton86, three_frames):
    text = three_frames.replace("\r\n3\r\n", "\r\n2\r\n")
    assert_error(write(tmp_path, text), skeleton86, line_of(text, "2", 2), r"frame number 2 is duplicated: expected 3")


def test_frames_out_of_order(tmp_path, skeleton86, three_frames):
    text = three_frames.replace("\r\n3\r\n", "\r\n7\r\n")
    assert_error(write(tmp_path, text), skeleton86, line_of(text, "7"), r"frame number 7 is out of order: expected 3")


def test_bone_repeated_within_a_frame(tmp_path, skeleton86, three_frames):
    text = three_frames.replace("rfingers 7.12502", "rfingers 7.12502\r\nrfingers 7.12502", 1)
    assert_error(write(tmp_path, text), skeleton86, line_of(text, "rfingers", 2), r"'rfingers' appears twice in frame 1")


def test_empty_file(tmp_path, skeleton86):
    assert_error(write(tmp_path, ""), skeleton86, None, r"empty file")


def test_header_only_file_is_empty(tmp_path, skeleton86):
    assert_error(write(tmp_path, ":FULLY-SPECIFIED\r\n:DEGREES\r\n"), skeleton86, None, r"empty file")


def test_missing_file_is_a_format_error_naming_it(tmp_path, skeleton86):
    assert_error(tmp_path / "absent.amc", skeleton86, None, r"cannot read file")
