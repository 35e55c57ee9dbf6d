"""The feature matrices the chapters segment."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import mocaplib
from mocaplib.errors import InputError
from mocaplib.features import (
    cuts_to_resampled_frames,
    cuts_to_source_frames,
    drop_constant_columns,
    preprocess,
    resample,
    resample_factor,
    standardise,
)


def test_joint_angles_are_the_56_non_root_columns():
    motion = mocaplib.load_trial("86_01")
    X = mocaplib.joint_angles(motion)
    assert X.shape == (4579, 56)
    np.testing.assert_array_equal(X, motion.values[:, 6:])  # the thesis listing's columns 7:62
    assert X.flags.writeable


def test_quaternion_pose_is_56_d_unit_and_continuous():
    motion = mocaplib.load_trial("86_01")
    Q = mocaplib.quaternion_pose(motion)
    assert Q.shape == (4579, 56)
    quats = Q.reshape(len(Q), 14, 4)
    np.testing.assert_allclose(np.linalg.norm(quats, axis=2), 1.0, atol=1e-12)
    assert (np.einsum("tjk,tjk->tj", quats[1:], quats[:-1]) >= 0).all()


def test_quaternion_pose_encodes_the_joint_rotation(skeleton86):
    channels = skeleton86.channels()
    values = np.zeros((1, len(channels)))
    values[0, channels.index("lowerback.rx")] = 30.0
    motion = mocaplib.Motion(values=values, channels=channels, fps=120.0, skeleton=skeleton86)
    q = mocaplib.quaternion_pose(motion, joints=("lowerback", "head"))
    # lowerback's axis is 0 0 0, so C M C^-1 is the 30 degree rotation about x itself
    np.testing.assert_allclose(q[0, :4], Rotation.from_euler("x", 30, degrees=True).as_quat(), atol=1e-12)
    np.testing.assert_allclose(q[0, 4:], [0, 0, 0, 1], atol=1e-12)


def test_joint_positions_root_relative():
    motion = mocaplib.load_trial("02_01")
    P = mocaplib.joint_positions(motion)
    assert P.shape == (343, 90)
    full = mocaplib.forward_kinematics(motion).positions
    np.testing.assert_allclose(P[:, :3], full[:, 1] - full[:, 0])


# --- preprocessing ---------------------------------------------------------------------------



def test_the_six_constant_cmu_angles_are_dropped():
    motion = mocaplib.load_trial("86_01")
    kept, dropped = drop_constant_columns(mocaplib.joint_angles(motion))
    names = [mocaplib.features.joint_angle_channels(motion)[i] for i in dropped]
    assert kept.shape == (4579, 50)
    assert names == ["rclavicle.ry", "rclavicle.rz", "rfingers.rx", "lclavicle.ry", "lclavicle.rz", "lfingers.rx"]
    with pytest.raises(InputError, match="constant"):
        drop_constant_columns(np.ones((5, 2)))


def test_standardise_uses_the_trial_mean_and_population_std():
    X = np.array([[1.0, 10.0], [2.0, 10.0], [3.0, 40.0]])
    Z, mean, std = standardise(X)
    np.testing.assert_allclose(mean, [2.0, 20.0])
    np.testing.assert_allclose(std, [np.sqrt(2 / 3), np.sqrt(200.0)])  # ddof = 0
    np.testing.assert_allclose(Z.mean(axis=0), 0.0, atol=1e-15)
    np.testing.assert_allclose(Z.std(axis=0), 1.0)
    with pytest.raises(InputError, match="constant"):
        standardise(np.array([[1.0, 5.0], [2.0, 5.0]]))


def test_resample_averages_blocks_and_keeps_a_short_last_block():
    X = np.arange(10, dtype=float)[:, None] * [1.0, -2.0]
    Y = resample(X, fps=120.0, target_fps=30.0)
    np.testing.assert_allclose(Y[:, 0], [1.5, 5.5, 8.5])  # frames 1-4, 5-8, 9-10
    np.testing.assert_allclose(Y[:, 1], -2 * Y[:, 0])
    np.testing.assert_array_equal(resample(X, fps=120.0, target_fps=120.0), X)
    assert resample_factor(120.0, 40.0) == 3
    for bad in (50.0, 0.0, 240.0):
        with pytest.raises(InputError):
            resample_factor(120.0, bad)


def test_cut_mapping_between_rates_is_exact():
    n = 4579  # 86_01: 1145 blocks of 4, the last of 3 frames
    # block c (1-based) holds input frames 4c-3 .. 4c, so a cut after block c is input frame 4c
    np.testing.assert_array_equal(cuts_to_source_frames([1, 2, 300, 1144], factor=4, n_source_frames=n), [4, 8, 1200, 4576])
    # the other way: input cut t lies in block ceil(t / 4); a cut in the last block is dropped
    np.testing.assert_array_equal(cuts_to_resampled_frames([4, 5, 8, 1201, 4577], factor=4, n_source_frames=n), [1, 2, 301])
    # round trip on every possible block cut
    every = np.arange(1, 1145)
    np.testing.assert_array_equal(
        cuts_to_resampled_frames(cuts_to_source_frames(every, factor=4, n_source_frames=n), factor=4, n_source_frames=n), every
    )
    with pytest.raises(InputError):
        cuts_to_source_frames([1145], factor=4, n_source_frames=n)  # the last block is not a cut
    # a segment of blocks .. c is exactly the input frames .. 4c: the block means agree
    X = np.random.default_rng(0).normal(size=(n, 2))
    Y = resample(X, fps=120.0, target_fps=30.0)
    np.testing.assert_allclose(Y[:300].sum(axis=0) * 4, X[:1200].sum(axis=0))


def test_preprocess_composes_and_records_the_steps():
    X = mocaplib.joint_angles(mocaplib.load_trial("86_09"))
    pre = preprocess(X, fps=120.0, target_fps=30.0)
    assert pre.X.shape == (-(-len(X) // 4), 50) and pre.factor == 4 and pre.fps == 30.0
    assert pre.dropped_columns.size == 6 and pre.kept_columns.size == 50
    Z, _, _ = standardise(drop_constant_columns(X)[0])
    np.testing.assert_allclose(pre.X, resample(Z, fps=120.0, target_fps=30.0))
    np.testing.assert_array_equal(pre.cuts_to_source([10]), [40])
    plain = preprocess(X, drop_constant=False, standardise_columns=False)
    np.testing.assert_array_equal(plain.X, X)
    with pytest.raises(InputError, match="constant"):
        preprocess(X, drop_constant=False)
