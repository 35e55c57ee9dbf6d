"""Forward kinematics against positions computed independently (mocgui of Zhou et al.)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.io

import mocaplib
from mocaplib.data import locate


@pytest.mark.parametrize("trial", ["02_01", "02_02"])
def test_matches_mocgui_positions_in_every_frame(trial):
    reference = scipy.io.loadmat(locate(f"02/{trial}.mat"))
    motion = mocaplib.load_trial(trial)
    # The .mat holds the AMC values it was computed from: the same numbers as our reader's.
    np.testing.assert_array_equal(motion.values, reference["Dof"].T)
    fk = mocaplib.forward_kinematics(motion)
    assert fk.positions.shape == reference["cord"].shape == (motion.n_frames, 31, 3)
    assert np.abs(fk.positions - reference["cord"]).max() < 1e-9
    # joint k > 0 is the end of ASF bone k; mocgui's connectivity is the same tree (1-based)
    conn = {tuple(pair) for pair in reference["conn"].astype(int) - 1}
    assert conn == set(fk.bones())


def test_rest_pose_follows_bone_directions(skeleton86):
    fk = mocaplib.rest_pose(skeleton86)
    lfemur = fk.joints.index("lfemur")
    ltibia = fk.joints.index("ltibia")
    bone = skeleton86.bone("ltibia")
    np.testing.assert_allclose(fk.positions[0, ltibia] - fk.positions[0, lfemur], bone.length * np.array(bone.direction), atol=1e-12)


def test_bone_lengths_are_preserved_in_motion():
    motion = mocaplib.load_trial("86_01")
    fk = mocaplib.forward_kinematics(motion)
    for parent, child in fk.bones():
        lengths = np.linalg.norm(fk.positions[:, child] - fk.positions[:, parent], axis=1)
        bone = motion.skeleton.bone(fk.joints[child])
        # the file's directions are rounded to 6 digits, not exactly unit: used as given
        np.testing.assert_allclose(lengths, bone.length * np.linalg.norm(bone.direction), rtol=1e-12)


def test_root_translation_moves_every_joint_alike(skeleton86):
    channels = skeleton86.channels()
    values = np.zeros((2, len(channels)))
    values[1, :3] = [1.0, 2.0, -3.0]
    motion = mocaplib.Motion(values=values, channels=channels, fps=120.0, skeleton=skeleton86)
    positions = mocaplib.forward_kinematics(motion).positions
    np.testing.assert_allclose(positions[1] - positions[0], np.broadcast_to([1.0, 2.0, -3.0], positions[0].shape), atol=1e-12)


def test_written_out_chain_equals_the_library_on_real_data():
    from mocaplib.chapters import ch2

    motion = mocaplib.load_trial("86_01")
    fk = mocaplib.forward_kinematics(motion)
    for frame in (1, 2290, motion.n_frames):
        chain = np.array([ch2.joint_position_by_chain(motion, joint, frame) for joint in fk.joints])
        np.testing.assert_allclose(chain, fk.positions[frame - 1], atol=1e-10)
    # without the axis frames the answer is wrong (the thesis's formula has none): by decimetres
    gap = np.linalg.norm(ch2.joint_position_by_chain(motion, "lhand", 1000, with_axis=False) - fk.joint("lhand")[999])
    assert gap > 5.0


def test_chain_rejects_bad_input(skeleton86):
    from mocaplib.chapters import ch2
    from mocaplib.errors import InputError

    motion = mocaplib.load_trial("86_01")
    with pytest.raises(InputError):
        ch2.joint_position_by_chain(motion, "nose", 1)
    with pytest.raises(InputError):
        ch2.joint_position_by_chain(motion, "lhand", motion.n_frames + 1)
    with pytest.raises(InputError):
        ch2.axis_rotation("w", 10.0)


def test_axis_rotation_is_right_handed():
    from mocaplib.chapters import ch2

    np.testing.assert_allclose(ch2.axis_rotation("z", 90.0) @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(ch2.axis_rotation("x", 90.0) @ [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(ch2.axis_rotation("y", 90.0) @ [0.0, 0.0, 1.0], [1.0, 0.0, 0.0], atol=1e-12)


def test_notebook_statements_of_chapter_2():
    """The sentences of notebooks/02_background.ipynb: mocgui agreement, the 20 Hz walk."""
    from mocaplib.chapters import ch2

    check = ch2.forward_kinematics_check()
    assert check["same_amc_values"].all() and (check["max_abs_difference"] < 1e-12).all()
    pace = ch2.walking_pace().set_index("frame_rate")
    # at 120 fps an ordinary (slow) walk; at 20 Hz one step every five seconds
    assert 0.6 < pace.loc[120.0, "step_period_s"] < 1.2 and 0.3 < pace.loc[120.0, "speed_m_per_s"] < 2.0
    assert pace.loc[20.0, "step_period_s"] > 4.5
