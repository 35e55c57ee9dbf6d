"""Hostile and damaged ASF/AMC input, one test per case.

Each damaged file must end in :class:`mocaplib.MocapFormatError` naming the file, the 1-based line
and what was expected, or be read with the right values; every bad parameter ends in
:class:`mocaplib.InputError`. The copies are small pieces of CMU's own 86.asf and 86_01.amc.
"""

from __future__ import annotations

import math
import os
import re

import numpy as np
import pytest

import mocaplib
from mocaplib import InputError, MocapFormatError, read_amc, read_asf, write_amc
from mocaplib.asf import MAX_ABS_ANGLE_DEG

# --- helpers ----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def asf_bytes(asf86_path) -> bytes:
    return asf86_path.read_bytes()


@pytest.fixture(scope="module")
def amc_bytes(amc8601_path) -> bytes:
    """Header and first three frames of 86_01.amc (CMU's CRLF line ends)."""
    raw = amc8601_path.read_bytes()
    return raw[: raw.index(b"\r\n4\r\n") + 2]


@pytest.fixture(scope="module")
def reference(skeleton86, amc_bytes, tmp_path_factory):
    path = tmp_path_factory.mktemp("ref") / "ref.amc"
    path.write_bytes(amc_bytes)
    return read_amc(path, skeleton86)


def put(tmp_path, data: bytes, name: str = "t.amc"):
    path = tmp_path / name
    path.write_bytes(data)
    return path


def lines_of(data: bytes) -> list[bytes]:
    """Lines split on LF, CRLF and CR only (the readers' rule)."""
    return data.replace(b"\r\n", b"\n").replace(b"\r", b"\n").split(b"\n")


def line_no(data: bytes, startswith: bytes, occurrence: int = 1) -> int:
    hits = [i + 1 for i, line in enumerate(lines_of(data)) if line.strip().startswith(startswith)]
    return hits[occurrence - 1]


def frame_line(data: bytes, number: int) -> int:
    return next(i + 1 for i, line in enumerate(lines_of(data)) if line.strip() == str(number).encode())


def amc_error(path, skeleton, line: int | None, pattern: str) -> MocapFormatError:
    with pytest.raises(MocapFormatError) as info:
        read_amc(path, skeleton)
    return check(info.value, path, line, pattern)


def asf_error(path, line: int | None, pattern: str) -> MocapFormatError:
    with pytest.raises(MocapFormatError) as info:
        read_asf(path)
    return check(info.value, path, line, pattern)


def check(error: MocapFormatError, path, line, pattern) -> MocapFormatError:
    assert error.path == str(path) and str(path) in str(error)
    assert error.line == line, str(error)
    if line is not None:
        assert f"line {line}," in str(error) or f"line {line}:" in str(error)
    assert re.search(pattern, error.reason), error.reason
    return error


def replace_line(data: bytes, lineno: int, new: bytes) -> bytes:
    """``data`` with line ``lineno`` (1-based, CRLF file) replaced by ``new``."""
    parts = data.split(b"\r\n")
    parts[lineno - 1] = new
    return b"\r\n".join(parts)


# --- AMC: partial data ------------------------------------------------------------------------


def test_amc_truncated_inside_frame_1(tmp_path, skeleton86, amc_bytes):
    cut = amc_bytes.index(b"\r\nlfemur", amc_bytes.index(b"\r\n1\r\n")) + 2
    data = amc_bytes[:cut]
    n_lines = 1 + sum(1 for bone in skeleton86.bones if bone.dof)  # root and the bones with DOFs
    amc_error(put(tmp_path, data), skeleton86, frame_line(data, 1), rf"frame 1 ends at the end of the file without lines for lfemur, ltibia, lfoot, ltoes .*{n_lines} bones")


def test_amc_bone_missing_from_every_frame(tmp_path, skeleton86, amc_bytes):
    data = b"\r\n".join(line for line in amc_bytes.split(b"\r\n") if not line.startswith(b"rthumb "))
    amc_error(put(tmp_path, data), skeleton86, frame_line(data, 1), r"frame 1 ends at line \d+ without lines for rthumb")


def test_amc_bone_missing_from_a_later_frame_only(tmp_path, skeleton86, amc_bytes):
    line = line_no(amc_bytes, b"rthumb ", 2)
    data = b"\r\n".join(part for i, part in enumerate(amc_bytes.split(b"\r\n"), start=1) if i != line)
    amc_error(put(tmp_path, data), skeleton86, frame_line(data, 2), r"frame 2 ends at line \d+ without lines for rthumb")


def test_amc_frame_truncated_inside_a_bone_line(tmp_path, skeleton86, amc_bytes):
    data = amc_bytes[: amc_bytes.rindex(b"rfemur ") + len(b"rfemur 12.3")]
    amc_error(put(tmp_path, data), skeleton86, len(lines_of(data)), r"'rfemur' has 3 DOFs in the skeleton, found 1 values")


def test_amc_zero_dof_bone_line_is_accepted_and_ignored(tmp_path, skeleton86, amc_bytes, reference):
    data = amc_bytes.replace(b"\r\nrfemur ", b"\r\nrhipjoint\r\nrfemur ")
    motion = read_amc(put(tmp_path, data), skeleton86)
    assert motion.channels == reference.channels
    np.testing.assert_array_equal(motion.values, reference.values)


# --- AMC: non-finite and absurd values --------------------------------------------------------


@pytest.mark.parametrize("token", [b"nan", b"NaN", b"inf", b"-inf", b"Infinity", b"1e400", b"-1e400"])
def test_amc_non_finite_value(tmp_path, skeleton86, amc_bytes, token):
    line = line_no(amc_bytes, b"lfemur ", 2)
    data = replace_line(amc_bytes, line, b"lfemur -10.5 " + token + b" 3.25")
    amc_error(put(tmp_path, data), skeleton86, line, r"bone 'lfemur'.*expected a finite number")


@pytest.mark.parametrize("token", [b"1e200", b"-1e200", b"100001"])
def test_amc_absurd_angle(tmp_path, skeleton86, amc_bytes, token):
    line = line_no(amc_bytes, b"head ", 3)
    data = replace_line(amc_bytes, line, b"head 1.0 " + token + b" 2.0")
    amc_error(put(tmp_path, data), skeleton86, line, r"angle .*'head\.ry'.* beyond .*100000 degrees")


def test_amc_absurd_root_translation(tmp_path, skeleton86, amc_bytes):
    line = line_no(amc_bytes, b"root ", 2)
    data = replace_line(amc_bytes, line, b"root 1.5 2e6 3 4 5 6")
    amc_error(put(tmp_path, data), skeleton86, line, r"'root\.TY'.* beyond .*1000000 length units")


def test_amc_angle_bound_in_radians(tmp_path, skeleton86, amc_bytes):
    line = line_no(amc_bytes, b"head ", 1)
    radians = amc_bytes.replace(b":DEGREES", b":RADIANS")
    limit = math.radians(MAX_ABS_ANGLE_DEG)
    inside = replace_line(radians, line, f"head 0 {0.99 * limit!r} 0".encode())
    motion = read_amc(put(tmp_path, inside, "in.amc"), skeleton86)
    assert motion.values[0, motion.channel_index("head.ry")] == 0.99 * limit
    outside = replace_line(radians, line, f"head 0 {1.01 * limit!r} 0".encode())
    amc_error(put(tmp_path, outside, "out.amc"), skeleton86, line, r"beyond .*radians")


def test_amc_large_but_real_angles_are_read(tmp_path, skeleton86, amc_bytes):
    line = line_no(amc_bytes, b"root ", 1)
    data = replace_line(amc_bytes, line, b"root 1 2 3 -2173.23 99999.5 0")
    motion = read_amc(put(tmp_path, data), skeleton86)
    np.testing.assert_array_equal(motion.values[0, :6], [1, 2, 3, -2173.23, 99999.5, 0])


@pytest.mark.parametrize("token", [b"1_0", b"0x10", b"1,5", b"\xb2", b"1.5\xa0"])
def test_amc_value_that_python_float_might_accept(tmp_path, skeleton86, amc_bytes, token):
    line = line_no(amc_bytes, b"ltibia ", 2)
    data = replace_line(amc_bytes, line, b"ltibia " + token)
    amc_error(put(tmp_path, data), skeleton86, line, r"expected a number .*for bone 'ltibia'")


def test_amc_error_after_the_first_bad_value_reports_the_first(tmp_path, skeleton86, amc_bytes):
    first = line_no(amc_bytes, b"ltibia ", 2)
    second = line_no(amc_bytes, b"ltibia ", 3)
    data = replace_line(replace_line(amc_bytes, second, b"ltibia abc"), first, b"ltibia 1e999")
    amc_error(put(tmp_path, data), skeleton86, first, r"finite")


# --- AMC: frame numbers -----------------------------------------------------------------------


def test_amc_superscript_frame_number(tmp_path, skeleton86, amc_bytes):
    line = frame_line(amc_bytes, 2)
    data = replace_line(amc_bytes, line, b"\xb2")  # latin-1 superscript two: str.isdigit() says True
    amc_error(put(tmp_path, data), skeleton86, line, r"expected a frame number \(ASCII digits\) or a bone line")


def test_amc_frame_number_with_5000_digits(tmp_path, skeleton86, amc_bytes):
    line = frame_line(amc_bytes, 2)
    data = replace_line(amc_bytes, line, b"9" * 5000)
    amc_error(put(tmp_path, data), skeleton86, line, r"frame number of 5000 digits; expected at most 9")


# --- AMC: line ends, control characters, encodings --------------------------------------------


@pytest.mark.parametrize("byte", [b"\x0c", b"\x0b", b"\x85", b"\x1c", b"\x1d", b"\x1e", b"\xe2\x80\xa8"])
def test_amc_line_break_like_byte_in_a_comment(tmp_path, skeleton86, amc_bytes, reference, byte):
    comment = b"# a comment with " + byte + b" inside it"
    data = amc_bytes.replace(b":FULLY-SPECIFIED", comment + b"\r\n:FULLY-SPECIFIED", 1)
    np.testing.assert_array_equal(read_amc(put(tmp_path, data), skeleton86).values, reference.values)
    # line numbers after the comment are not shifted
    line = line_no(data, b"ltibia ", 2)
    bad = replace_line(data, line, b"ltibia abc")
    amc_error(put(tmp_path, bad, "bad.amc"), skeleton86, line, r"expected a number")


def test_amc_lone_cr_line_ends(tmp_path, skeleton86, amc_bytes, reference):
    data = amc_bytes.replace(b"\r\n", b"\r")
    np.testing.assert_array_equal(read_amc(put(tmp_path, data), skeleton86).values, reference.values)


def test_amc_mixed_line_ends_count_each_break_once(tmp_path, skeleton86, amc_bytes):
    mixed = amc_bytes.replace(b"\r\n", b"\n", 20).replace(b"\r\n", b"\r", 20)
    line = line_no(amc_bytes, b"ltibia ", 3)
    parts = lines_of(mixed)
    parts[line - 1] = b"ltibia abc"
    amc_error(put(tmp_path, b"\n".join(parts)), skeleton86, line, r"expected a number")


def test_amc_control_character_in_a_data_line(tmp_path, skeleton86, amc_bytes):
    line = line_no(amc_bytes, b"rclavicle ", 1)
    data = replace_line(amc_bytes, line, b"rclavicle 1.0\x00 2.0")
    amc_error(put(tmp_path, data), skeleton86, line, r"control character U\+0000")


def test_amc_utf8_bom_is_accepted(tmp_path, skeleton86, amc_bytes, reference):
    motion = read_amc(put(tmp_path, b"\xef\xbb\xbf" + amc_bytes), skeleton86)
    np.testing.assert_array_equal(motion.values, reference.values)


def test_amc_utf8_bom_keeps_line_numbers(tmp_path, skeleton86, amc_bytes):
    line = line_no(amc_bytes, b"ltibia ", 1)
    data = b"\xef\xbb\xbf" + replace_line(amc_bytes, line, b"ltibia abc")
    amc_error(put(tmp_path, data), skeleton86, line, r"expected a number")


def test_amc_utf16_is_named(tmp_path, skeleton86, amc_bytes):
    data = amc_bytes.decode("latin-1").encode("utf-16")
    amc_error(put(tmp_path, data), skeleton86, 1, r"UTF-16")


# --- AMC: conflicting header ------------------------------------------------------------------


def test_amc_degrees_and_radians(tmp_path, skeleton86, amc_bytes):
    data = amc_bytes.replace(b":DEGREES\r\n", b":DEGREES\r\n:RADIANS\r\n")
    amc_error(put(tmp_path, data), skeleton86, line_no(data, b":RADIANS"), r":RADIANS.*conflicts with :DEGREES \(line \d+\)")


def test_amc_repeated_header_keyword(tmp_path, skeleton86, amc_bytes):
    data = amc_bytes.replace(b":DEGREES\r\n", b":DEGREES\r\n:DEGREES\r\n")
    amc_error(put(tmp_path, data), skeleton86, line_no(data, b":DEGREES", 2), r"':DEGREES' appears twice")


# --- AMC: frame rate ----------------------------------------------------------------------------


@pytest.mark.parametrize("fps", [0, 0.0, -120, float("nan"), float("inf"), "120", True, None])
def test_read_amc_refuses_a_bad_frame_rate_at_once(tmp_path, skeleton86, fps):
    with pytest.raises(InputError, match=r"fps .*expected a finite number > 0"):
        read_amc(tmp_path / "not_even_there.amc", skeleton86, fps=fps)


def test_motion_refuses_a_bad_frame_rate(skeleton86, reference):
    with pytest.raises(InputError, match=r"fps"):
        mocaplib.Motion(values=reference.values, channels=reference.channels, fps=0.0, skeleton=skeleton86)


def test_read_amc_refuses_something_else_than_a_skeleton(tmp_path, amc_bytes):
    with pytest.raises(InputError, match=r"skeleton"):
        read_amc(put(tmp_path, amc_bytes), "86.asf")


def test_frame_rate_is_recorded(tmp_path, skeleton86, amc_bytes):
    motion = read_amc(put(tmp_path, amc_bytes), skeleton86, fps=np.float32(60))
    assert motion.fps == 60.0 and type(motion.fps) is float and motion.duration == 3 / 60


# --- write_amc --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "frames, pattern",
    [
        ((0, 10), r"1 <= first <= last <= 3"),
        ((2, 1), r"1 <= first <= last <= 3"),
        ((1, 4), r"1 <= first <= last <= 3"),
        ((-3, -1), r"1 <= first <= last <= 3"),
        ((1.0, 2), r"two integers"),
        ((1, 2.5), r"two integers"),
        (("1", "2"), r"two integers"),
        ((True, 2), r"two integers"),
        ((1,), r"two integers"),
        ((1, 2, 3), r"two integers"),
        (5, r"two integers"),
        ((1, 10**30), r"1 <= first <= last <= 3"),
    ],
)
def test_write_amc_refuses_a_bad_frame_range(tmp_path, reference, frames, pattern):
    with pytest.raises(InputError, match=pattern):
        write_amc(tmp_path / "x.amc", reference, frames=frames)
    assert list(tmp_path.iterdir()) == []


def test_write_amc_accepts_numpy_integers(tmp_path, skeleton86, reference):
    path = write_amc(tmp_path / "x.amc", reference, frames=(np.int64(2), np.int32(3)))
    np.testing.assert_array_equal(read_amc(path, skeleton86).values, reference.values[1:3])


def _renamed(asf_bytes: bytes, amc_bytes: bytes, old: bytes, new: bytes) -> tuple[bytes, bytes]:
    asf = re.sub(rb"\b" + old + rb"\b", new, asf_bytes)
    amc = re.sub(rb"(?m)^" + old + rb" ", new + b" ", amc_bytes)
    return asf, amc


@pytest.mark.parametrize("new_name", ["rthümb".encode("latin-1"), "rthümb".encode("utf-8"), "拇指".encode("utf-8"), b"r\xa0thumb"])
def test_non_ascii_bone_names_are_read_and_written_back(tmp_path, asf_bytes, amc_bytes, reference, new_name):
    asf, amc = _renamed(asf_bytes, amc_bytes, b"rthumb", new_name)
    skeleton = read_asf(put(tmp_path, asf, "s.asf"))
    motion = read_amc(put(tmp_path, amc, "m.amc"), skeleton)
    name = new_name.decode("latin-1")
    assert name in skeleton.bone_names and f"{name}.rx" in motion.channels
    np.testing.assert_array_equal(motion.values, reference.values)
    out = write_amc(tmp_path / "out.amc", motion)
    assert (b"\n" + new_name + b" ") in out.read_bytes()
    back = read_amc(out, skeleton)
    assert back.channels == motion.channels
    np.testing.assert_array_equal(back.values, motion.values)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.amc", "out.amc", "s.asf"]


def test_write_amc_refuses_a_name_outside_latin_1_before_writing(tmp_path, skeleton86, reference):
    channels = tuple(c.replace("rthumb", "拇指") for c in reference.channels)
    motion = mocaplib.Motion(values=reference.values, channels=channels, fps=120.0, skeleton=skeleton86)
    with pytest.raises(InputError, match=r"'拇指'.*Latin-1"):
        write_amc(tmp_path / "x.amc", motion)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("value", [np.nan, np.inf, 1e200])
def test_write_amc_refuses_values_the_reader_would_refuse(tmp_path, reference, value):
    values = reference.values.copy()
    values[1, 10] = value
    motion = mocaplib.Motion(values=values, channels=reference.channels, fps=120.0, skeleton=reference.skeleton)
    with pytest.raises(InputError, match=rf"frame 2.*{re.escape(reference.channels[10])}"):
        write_amc(tmp_path / "x.amc", motion)
    assert list(tmp_path.iterdir()) == []


class Interrupted(BaseException):
    """Stands for KeyboardInterrupt without stopping pytest."""


@pytest.mark.parametrize("failure", [OSError("disk full"), Interrupted()])
def test_write_amc_failure_leaves_no_temporary_file_and_keeps_the_old_one(tmp_path, reference, monkeypatch, failure):
    target = tmp_path / "seg_001.amc"
    target.write_bytes(b"old content")

    def fail(*args, **kwargs):
        raise failure

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(type(failure)):
        write_amc(target, reference)
    assert [p.name for p in tmp_path.iterdir()] == ["seg_001.amc"]
    assert target.read_bytes() == b"old content"


def test_write_amc_uses_a_unique_temporary_name(tmp_path, skeleton86, reference):
    target = tmp_path / "seg.amc"
    other = tmp_path / "seg.amc.part"  # another writer's temporary file of the same target
    other.write_bytes(b"someone else's")
    write_amc(target, reference)
    assert other.read_bytes() == b"someone else's"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["seg.amc", "seg.amc.part"]
    np.testing.assert_array_equal(read_amc(target, skeleton86).values, reference.values)


def test_write_amc_refuses_something_else_than_a_motion(tmp_path):
    with pytest.raises(InputError, match=r"Motion"):
        write_amc(tmp_path / "x.amc", np.zeros((3, 62)))


# --- write_amc comments -------------------------------------------------------------------------


def test_write_amc_comments_come_first_and_are_ignored_by_the_reader(tmp_path, skeleton86, reference):
    comments = ["source: 86_01.amc", "frames 551-1150 of 4579", ""]
    path = write_amc(tmp_path / "c.amc", reference, comments=comments)
    lines = path.read_bytes().split(b"\n")
    assert lines[:4] == [b"# source: 86_01.amc", b"# frames 551-1150 of 4579", b"#", b":FULLY-SPECIFIED"]
    back = read_amc(path, skeleton86)
    np.testing.assert_array_equal(back.values, reference.values)
    assert back.channels == reference.channels


def test_write_amc_comments_in_latin_1(tmp_path, skeleton86, reference):
    path = write_amc(tmp_path / "c.amc", reference, comments=["Größe"])
    assert path.read_bytes().startswith("# Größe\n".encode("latin-1"))
    np.testing.assert_array_equal(read_amc(path, skeleton86).values, reference.values)


@pytest.mark.parametrize("comment", ["two\nlines", "cr\rinside", "tab\tinside", "nul\x00", "nel\x85", "del\x7f", "ls\u2028"])
def test_write_amc_refuses_a_comment_with_a_control_character(tmp_path, reference, comment):
    with pytest.raises(InputError, match=r"comment 2 .*character U\+[0-9A-F]{4}, a control character or line break"):
        write_amc(tmp_path / "c.amc", reference, comments=["fine", comment])
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("comments, pattern", [("one string", r"sequence of str"), ([b"bytes"], r"comment 1 .*str"), (["中文"], r"comment 1 .*Latin-1")])
def test_write_amc_refuses_bad_comments(tmp_path, reference, comments, pattern):
    with pytest.raises(InputError, match=pattern):
        write_amc(tmp_path / "c.amc", reference, comments=comments)
    assert list(tmp_path.iterdir()) == []


# --- short reprs --------------------------------------------------------------------------------


def test_motion_and_skeleton_reprs_are_short(skeleton86):
    motion = mocaplib.load_trial("86_01")
    assert repr(motion) == "Motion('86_01', 4579 frames x 62 channels, 120 fps, deg)"
    assert repr(skeleton86) == "Skeleton('VICON' from '86.asf', 30 bones, 62 channels, deg)"
    assert repr(motion.frames(1, 10)) == "Motion('86_01[1:10]', 10 frames x 62 channels, 120 fps, deg)"


# --- ASF --------------------------------------------------------------------------------------


def asf_with(asf_bytes: bytes, old: bytes, new: bytes, count: int = 1) -> bytes:
    assert old in asf_bytes, old
    return asf_bytes.replace(old, new, count)


@pytest.mark.parametrize("token", [b"nan", b"inf", b"-inf", b"1e400", b"Infinity"])
@pytest.mark.parametrize("field", [b"length 7.95556", b"direction 0.34202", b"axis 0 0 20", b"position 0", b"orientation 0"])
def test_asf_non_finite_number(tmp_path, asf_bytes, field, token):
    key = field.split()[0]
    new = key + b" " + token + field[len(key) + 1 + len(field.split()[1]) :]
    data = asf_with(asf_bytes, field, new)
    asf_error(put(tmp_path, data, "t.asf"), line_no(data, new), r"expected a finite number")


@pytest.mark.parametrize(
    "old, new, pattern",
    [
        (b"length 7.95556", b"length 1e200", r"length .*beyond .*1000000 length units"),
        (b"length 7.95556", b"length -7.95556", r"length .*>= 0"),
        (b"axis 0 0 20", b"axis 0 0 1e200", r"angle .*beyond .*100000 degrees"),
        (b"orientation 0 0 0", b"orientation 0 200000 0", r"angle .*beyond .*100000 degrees"),
        (b"position 0 0 0", b"position 0 0 -5e6", r"beyond .*1000000 length units"),
        (b"direction 0.34202", b"direction 3e6", r"beyond .*1000000 length units"),
    ],
)
def test_asf_absurd_number(tmp_path, asf_bytes, old, new, pattern):
    data = asf_with(asf_bytes, old, new)
    asf_error(put(tmp_path, data, "t.asf"), line_no(data, new), pattern)


def test_asf_angle_bound_in_radians(tmp_path, asf_bytes):
    data = asf_with(asf_bytes, b"angle deg", b"angle rad")
    data = asf_with(data, b"axis 0 0 20", b"axis 0 0 1800")  # fine in degrees, absurd in radians
    asf_error(put(tmp_path, data, "t.asf"), line_no(data, b"axis 0 0 1800"), r"beyond .*radians")


def test_asf_limits_nan_refused_inf_accepted(tmp_path, asf_bytes):
    open_limits = asf_with(asf_bytes, b"limits (-160.0 20.0)", b"limits (-inf inf)")
    assert read_asf(put(tmp_path, open_limits, "ok.asf")).bone("lfemur").limits[0] == (-math.inf, math.inf)
    data = asf_with(asf_bytes, b"limits (-160.0 20.0)", b"limits (nan 20.0)")
    asf_error(put(tmp_path, data, "t.asf"), line_no(data, b"limits (nan"), r"limits .*expected a number or inf")


def test_asf_limits_low_above_high(tmp_path, asf_bytes):
    data = asf_with(asf_bytes, b"(-70.0 70.0)", b"(70.0 -70.0)")
    asf_error(put(tmp_path, data, "t.asf"), line_no(data, b"(70.0 -70.0)"), r"low <= high")


@pytest.mark.parametrize("token, pattern", [(b"\xb2", r"one integer"), (b"9" * 5000, r"at most 9 digits"), (b"1_0", r"one integer")])
def test_asf_bad_bone_id(tmp_path, asf_bytes, token, pattern):
    data = asf_with(asf_bytes, b"id 2 ", b"id " + token + b" ")
    asf_error(put(tmp_path, data, "t.asf"), line_no(data, b"id " + token), pattern)


def test_asf_repeated_bone_id(tmp_path, asf_bytes):
    data = asf_with(asf_bytes, b"id 2 ", b"id 3 ")  # lfemur now has ltibia's id
    asf_error(put(tmp_path, data, "t.asf"), line_no(data, b"id 3", 2), r"bone id 3 of 'ltibia' is also the id of 'lfemur' \(line \d+\)")


def test_asf_repeated_dof(tmp_path, asf_bytes):
    data = asf_with(asf_bytes, b"dof rx ry rz", b"dof rx rx rz")
    asf_error(put(tmp_path, data, "t.asf"), line_no(data, b"dof rx rx rz"), r"DOF 'rx' is listed twice")


def test_asf_two_root_sections(tmp_path, asf_bytes):
    data = asf_with(asf_bytes, b":bonedata", b":root\r\n   order TX TY TZ RX RY RZ\r\n   axis XYZ\r\n:bonedata")
    asf_error(put(tmp_path, data, "t.asf"), line_no(data, b":root", 2), r"section ':root' appears twice \(first at line \d+\)")


@pytest.mark.parametrize("section", [b":units", b":hierarchy", b":bonedata", b":documentation", b":name VICON"])
def test_asf_any_repeated_section(tmp_path, asf_bytes, section):
    data = asf_with(asf_bytes, b":root", section + b"\r\n:root")
    asf_error(put(tmp_path, data, "t.asf"), line_no(data, section, 2), r"appears twice")


def test_asf_repeated_order_in_root(tmp_path, asf_bytes):
    data = asf_with(asf_bytes, b"   axis XYZ\r\n   position", b"   axis XYZ\r\n   order TX TY TZ RZ RY RX\r\n   position")
    asf_error(put(tmp_path, data, "t.asf"), line_no(data, b"order TX TY TZ RZ"), r"'order' appears twice in :root \(first at line \d+\)")


def test_asf_repeated_limits_in_a_bone(tmp_path, asf_bytes):
    data = asf_with(asf_bytes, b"    limits (-10.0 170.0)\r\n", b"    limits (-10.0 170.0)\r\n    limits (-10.0 170.0)\r\n")
    asf_error(put(tmp_path, data, "t.asf"), line_no(data, b"limits (-10.0 170.0)", 2), r"repeats 'limits'")


def test_asf_conflicting_units(tmp_path, asf_bytes):
    data = asf_with(asf_bytes, b"  angle deg", b"  angle deg\r\n  angle rad")
    asf_error(put(tmp_path, data, "t.asf"), line_no(data, b"angle rad"), r"unit 'angle' appears twice")


@pytest.mark.parametrize("value", [b"nan", b"0", b"-1", b"inf"])
def test_asf_bad_length_unit(tmp_path, asf_bytes, value):
    data = asf_with(asf_bytes, b"length 0.45", b"length " + value)
    asf_error(put(tmp_path, data, "t.asf"), line_no(data, b"length " + value), r"finite number > 0")


@pytest.mark.parametrize("name, pattern", [(b"root", r"reserved"), (b"l.femur", r"'\.'"), (b"#lfemur", r"'#' or ':'"), (b"123", r"digits")])
def test_asf_bone_name_that_an_amc_file_could_not_hold(tmp_path, asf_bytes, name, pattern):
    data = asf_with(asf_bytes, b"name lfemur", b"name " + name)
    asf_error(put(tmp_path, data, "t.asf"), line_no(data, b"name " + name), pattern)


def test_asf_utf8_bom_is_accepted(tmp_path, asf_bytes, skeleton86):
    assert read_asf(put(tmp_path, b"\xef\xbb\xbf" + asf_bytes, "t.asf")).bones == skeleton86.bones


def test_asf_utf16_is_named(tmp_path, asf_bytes):
    asf_error(put(tmp_path, asf_bytes.decode("latin-1").encode("utf-16"), "t.asf"), 1, r"UTF-16")


@pytest.mark.parametrize("byte", [b"\x0c", b"\x85", b"\x1e", b"\xe2\x80\xa9"])
def test_asf_line_break_like_byte_in_a_comment(tmp_path, asf_bytes, skeleton86, byte):
    data = asf_with(asf_bytes, b"# -----", b"# --" + byte + b"---")
    assert read_asf(put(tmp_path, data, "t.asf")).bones == skeleton86.bones
    bad = asf_with(data, b"length 7.95556", b"length seven")
    asf_error(put(tmp_path, bad, "bad.asf"), line_no(asf_bytes, b"length 7.95556"), r"'length'")


def test_asf_lone_cr_line_ends(tmp_path, asf_bytes, skeleton86):
    assert read_asf(put(tmp_path, asf_bytes.replace(b"\r\n", b"\r"), "t.asf")).bones == skeleton86.bones


def test_asf_control_character_in_a_field(tmp_path, asf_bytes):
    data = asf_with(asf_bytes, b"length 7.95556", b"length 7.95\x00556")
    asf_error(put(tmp_path, data, "t.asf"), line_no(asf_bytes, b"length 7.95556"), r"control character U\+0000")


def test_asf_tab_separated_fields(tmp_path, asf_bytes, skeleton86):
    data = asf_bytes.replace(b"length 7.95556", b"length\t7.95556").replace(b":name VICON", b":name\tVICON")
    skeleton = read_asf(put(tmp_path, data, "t.asf"))
    assert skeleton.bones == skeleton86.bones and skeleton.name == "VICON"


# --- the real files still read identically --------------------------------------------------------


def naive_values(path) -> np.ndarray:
    """Every number of every bone line, in file order: an independent reading of a CMU file."""
    rows: list[list[float]] = []
    for line in path.read_text(encoding="ascii").splitlines():
        parts = line.split()
        if not parts or parts[0][0] in "#:":
            continue
        if parts[0].isdigit():
            rows.append([])
        else:
            rows[-1].extend(float(v) for v in parts[1:])
    return np.array(rows)


@pytest.mark.parametrize("trial", ["86_01", "86_10", "02_01", "02_02", "02_03", "02_04", "02_05", "02_06"])
def test_real_files_read_as_every_number_in_file_order(trial):
    motion = mocaplib.load_trial(trial)
    expected = naive_values(mocaplib.data.locate(trial))
    assert motion.values.shape == expected.shape
    np.testing.assert_array_equal(motion.values, expected)


# --- more structure -------------------------------------------------------------------------------


def test_amc_repeated_bone_in_a_file_with_non_ascii_text(tmp_path, skeleton86, amc_bytes):
    data = b"# caf\xe9\r\n" + amc_bytes.replace(b"\r\nrfingers ", b"\r\nrthumb 1 2\r\nrfingers ", 1)
    amc_error(put(tmp_path, data), skeleton86, line_no(data, b"rthumb ", 2), rf"'rthumb' appears twice in frame 1 \(first at line {line_no(data, b'rthumb ', 1)}\)")


def test_amc_header_keyword_with_text_after_it(tmp_path, skeleton86, amc_bytes):
    data = amc_bytes.replace(b":DEGREES", b":DEGREES please")
    amc_error(put(tmp_path, data), skeleton86, line_no(data, b":DEGREES"), r"expected :DEGREES alone on its line")


def test_amc_header_keyword_after_the_first_frame(tmp_path, skeleton86, amc_bytes):
    data = amc_bytes.replace(b"\r\n2\r\n", b"\r\n:RADIANS\r\n2\r\n")
    amc_error(put(tmp_path, data), skeleton86, line_no(data, b":RADIANS"), r"after the first frame; expected it before frame 1")


def test_amc_bone_line_before_the_first_frame(tmp_path, skeleton86, amc_bytes):
    data = amc_bytes.replace(b":DEGREES\r\n", b":DEGREES\r\nroot 1 2 3 4 5 6\r\n")
    amc_error(put(tmp_path, data), skeleton86, line_no(data, b"root 1 2 3"), r"expected a frame number before bone data")


def test_parse_amc_wants_text(skeleton86, amc_bytes):
    with pytest.raises(InputError, match=r"as str, got bytes"):
        mocaplib.amc.parse_amc(amc_bytes, skeleton86)


@pytest.mark.parametrize(
    "change, pattern",
    [({"angle_unit": "degrees"}, r"angle_unit"), ({"values": np.zeros(62)}, r"2-D"), ({"values": np.zeros((3, 61))}, r"one column per channel")],
)
def test_motion_checks_its_fields(reference, change, pattern):
    fields = {"values": reference.values, "channels": reference.channels, "fps": 120.0, "skeleton": reference.skeleton, **change}
    with pytest.raises(InputError, match=pattern):
        mocaplib.Motion(**fields)


def test_asf_section_keyword_with_text_after_it(tmp_path, asf_bytes):
    data = asf_with(asf_bytes, b":units", b":units mass 1.0")
    asf_error(put(tmp_path, data, "t.asf"), line_no(data, b":units"), r"expected nothing after ':units' on its line")


def test_asf_text_under_version(tmp_path, asf_bytes):
    data = asf_with(asf_bytes, b":version 1.10", b":version\r\n  1.10")
    asf_error(put(tmp_path, data, "t.asf"), line_no(data, b"1.10"), r"its value goes on the same line")


# --- seeded random damage: only the typed error, or a complete motion ----------------------------------


def damaged(data: bytes, rng: np.random.Generator) -> bytes:
    """``data`` with one to three random flips, deletions, insertions, truncations or copies."""
    out = bytearray(data)
    for _ in range(int(rng.integers(1, 4))):
        if not out:
            break
        i = int(rng.integers(len(out)))
        kind = int(rng.integers(6))
        if kind == 0:
            out[i] ^= 1 << int(rng.integers(8))
        elif kind == 1:
            del out[i : i + int(rng.integers(1, 20))]
        elif kind == 2:
            out[i:i] = bytes([int(rng.integers(256))])
        elif kind == 3:
            del out[i:]
        elif kind == 4:
            out[i:i] = [b"nan", b"1e400", b"\x85", b"\x0c", b"\r", b"_", b"9" * 30, b"#", b":"][int(rng.integers(9))]
        else:
            j = int(rng.integers(len(out)))
            out[i:i] = out[j : j + int(rng.integers(1, 60))]
    return bytes(out)


def test_random_damage_ends_in_the_typed_error_or_a_complete_result(skeleton86, asf_bytes, amc_bytes):
    rng = np.random.default_rng(20261215)
    text = amc_bytes.decode("latin-1")
    for _ in range(300):
        try:
            motion = mocaplib.amc.parse_amc(damaged(amc_bytes, rng).decode("latin-1"), skeleton86)
        except MocapFormatError as error:
            assert error.line is None or error.line >= 1
        else:
            assert motion.values.shape[1] == len(skeleton86.channels()) and np.isfinite(motion.values).all()
        try:
            skeleton = mocaplib.asf.parse_asf(damaged(asf_bytes, rng).decode("latin-1"))
            mocaplib.forward_kinematics(mocaplib.amc.parse_amc(text, skeleton))
        except MocapFormatError as error:
            assert error.line is None or error.line >= 1


def test_asf_repeated_bone_name_names_both_lines(tmp_path, asf_bytes):
    data = asf_with(asf_bytes, b"name ltibia", b"name lfemur")
    asf_error(put(tmp_path, data, "t.asf"), line_no(data, b"name lfemur", 2), rf"bone name 'lfemur' is also the name of the bone at line {line_no(data, b'name lfemur')}")


def test_a_path_with_a_nul_character(tmp_path, skeleton86, reference):
    with pytest.raises(InputError, match=r"NUL|null"):
        read_amc(str(tmp_path / "a\x00b.amc"), skeleton86)
    with pytest.raises(InputError, match=r"NUL|null"):
        read_asf(str(tmp_path / "a\x00b.asf"))
    with pytest.raises(InputError, match=r"NUL"):
        write_amc(str(tmp_path / "a\x00b.amc"), reference)
    assert list(tmp_path.iterdir()) == []
