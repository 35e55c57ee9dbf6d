"""tMHI pipeline: numpy vs OpenCV agreement on rendered data, orientation geometry, segmentation,
Hu-moment pose recogniser and the separability measure."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

import mocaplib
from mocaplib import tmhi
from mocaplib.errors import InputError
from mocaplib.render import render_silhouettes

PARAMS = tmhi.TMHIParams()


def circ(a, b):
    return np.abs((np.asarray(a) - np.asarray(b) + 180.0) % 360.0 - 180.0)


@pytest.fixture(scope="module")
def rendered():
    jp = mocaplib.forward_kinematics(mocaplib.load_trial("86_01"))
    return render_silhouettes(jp, view="side", frames=(1, 2400))  # 600 frames at 30 fps


@pytest.fixture(scope="module")
def both(rendered):
    cv = tmhi.run_tmhi(rendered, backend="opencv", keep_images=True)
    nump = tmhi.run_tmhi(rendered, backend="numpy", keep_images=True)
    return cv, nump


def moving_squares(n=12, size=(64, 64), shifts=((1, 0),), starts=((10, 20),), side=12):
    """Filled squares moving by (dcol, drow) pixels per frame."""
    frames = np.zeros((n,) + size[::-1], bool)
    for k in range(n):
        for (dc, dr), (c0, r0) in zip(shifts, starts):
            c, r = c0 + k * dc, r0 + k * dr
            frames[k, r:r + side, c:c + side] = True
    return frames, np.arange(n) / 30.0


def test_update_matches_opencv_stepwise():
    rng = np.random.default_rng(1)
    mhi_cv = np.zeros((30, 40), np.float32)
    mhi_np = np.zeros((30, 40), np.float32)
    sils = rng.random((40, 30, 40)) < 0.2
    clock = 1.0 + np.arange(40) / 30.0
    for k in range(40):
        cv2.motempl.updateMotionHistory(sils[k].astype(np.uint8), mhi_cv, float(clock[k]), 0.3)
        mhi_np = tmhi.update_mhi_numpy(mhi_np, sils[k], clock[k], 0.3)
        np.testing.assert_array_equal(mhi_np, mhi_cv)
    # the all-frames closed form is the same as repeated updates
    np.testing.assert_array_equal(tmhi.mhi_numpy(sils, clock, 0.3)[-1], mhi_cv)


def test_numpy_and_opencv_agree_on_rendered_data(both):
    cv, nump = both
    # tMHI and valid-gradient mask: bit-identical
    np.testing.assert_array_equal(nump.mhi, cv.mhi)
    np.testing.assert_array_equal(nump.mask, cv.mask)
    np.testing.assert_array_equal(nump.valid_pixels, cv.valid_pixels)
    # orientation of valid gradients: exact arctan vs OpenCV's approximation, within 0.02 degree
    valid = cv.mask == 1
    assert circ(nump.orientation[valid], cv.orientation[valid]).max() < 0.02
    # the recency-weighted global orientation, given OpenCV's own gradient images: < 0.001 degree
    g = tmhi.global_orientation_numpy(cv.orientation, cv.mask, cv.mhi, PARAMS.duration)
    assert circ(g, cv.raw_orientation).max() < 1e-3


def test_end_to_end_agreement(rendered, both):
    cv, nump = both
    moving = cv.valid_pixels >= PARAMS.min_valid_pixels
    np.testing.assert_array_equal(np.isnan(nump.global_orientation), np.isnan(cv.global_orientation))
    # with OpenCV's arctangent polynomial the two pipelines agree on every frame
    poly = tmhi.run_tmhi(rendered, backend="numpy", atan="opencv")
    assert circ(poly.raw_orientation, cv.raw_orientation).max() < 1e-3
    # with the exact arctangent, orientations that sit exactly on histogram-bin / window edges
    # (0, 45, 90, ... degrees: Sobel of binary stamps) fall on either side: small differences
    d = circ(nump.raw_orientation, cv.raw_orientation)[moving]
    assert np.median(d) < 0.5
    assert np.mean(d < 5.0) > 0.95


def test_global_orientation_of_translating_squares():
    for (dc, dr), expected in [((1, 0), 0.0), ((0, 1), 90.0), ((-1, 0), 180.0), ((0, -1), 270.0)]:
        frames, t = moving_squares(shifts=((dc, dr),), starts=((26, 26),))
        for backend in ("opencv", "numpy"):
            r = tmhi.run_tmhi(frames, t, backend=backend)
            assert circ(r.global_orientation[-1], expected) < 1e-3, (dc, dr, backend)
    assert tmhi.to_upward_angle(90.0) == 270.0


def test_diagonal_motion_is_pulled_to_the_histogram_edge():
    # A square moving diagonally leaves edges whose gradients are 0 and 90 degrees (plus a few
    # 45-degree corners). The reference angle is the lower edge of the fullest 30-degree bin (0)
    # and only orientations within 45 degrees of it are averaged, so the result is ~4 degrees,
    # not 45: a property of the algorithm as OpenCV implements it, reproduced by the numpy code.
    frames, t = moving_squares(shifts=((1, 1),), starts=((20, 20),))
    cv = tmhi.run_tmhi(frames, t, backend="opencv")
    nump = tmhi.run_tmhi(frames, t, backend="numpy", atan="opencv")
    assert 0 < cv.global_orientation[-1] < 10
    assert circ(nump.global_orientation, cv.global_orientation)[1:].max() < 1e-3


def test_still_silhouette_has_no_motion():
    frames = np.zeros((5, 32, 32), bool)
    frames[:, 8:20, 8:20] = True
    r = tmhi.run_tmhi(frames, np.arange(5) / 30.0)
    assert np.all(r.valid_pixels == 0) and np.all(np.isnan(r.global_orientation))
    assert np.all(r.motion_fraction == 0)


def test_segment_motion_separates_independent_motions():
    frames, t = moving_squares(n=10, size=(96, 64), shifts=((1, 0), (0, 1)), starts=((5, 5), (60, 5)))
    r = tmhi.run_tmhi(frames, t, keep_images=True)
    regions = tmhi.segment_motion(r, 9, frames[9])
    assert len(regions) == 2
    by_col = sorted(regions, key=lambda reg: reg.centroid[0])
    assert circ(by_col[0].orientation, 0.0) < 5 and circ(by_col[1].orientation, 90.0) < 5
    # regions lie outside the current silhouette, in the trail left behind
    assert not any((reg.mask & frames[9]).any() for reg in regions)
    with pytest.raises(InputError):
        tmhi.segment_motion(tmhi.run_tmhi(frames, t), 9, frames[9])


def test_hu_moments_invariance_and_opencv():
    img = np.zeros((80, 80), np.uint8)
    cv2.ellipse(img, (30, 40), (20, 8), 30, 0, 360, 1, -1)
    big = np.zeros((160, 160), np.uint8)
    cv2.ellipse(big, (90, 70), (40, 16), 30, 0, 360, 1, -1)
    h1, h2 = tmhi.hu_moments(img)[0], tmhi.hu_moments(big)[0]
    # the first two (well-conditioned for an ellipse; the others are near 0 by symmetry)
    np.testing.assert_allclose(h1[:2], h2[:2], atol=0.01)
    raw = tmhi.hu_moments(img, log_scale=False)[0]
    np.testing.assert_allclose(raw, cv2.HuMoments(cv2.moments(img, binaryImage=True)).ravel())


def test_mahalanobis_recogniser_synthetic():
    rng = np.random.default_rng(0)
    cov = np.array([[1.0, 0.8], [0.8, 1.0]])
    a = rng.multivariate_normal([0, 0], cov, 200)
    b = rng.multivariate_normal([3, 0], 0.5 * cov, 200)
    rec = tmhi.fit_pose_recogniser(np.vstack([a, b]), ["a"] * 200 + ["b"] * 200, ridge=0.0)
    x = np.array([[0.5, 0.2]])
    d = x - rec.means[0]
    expected = np.sqrt(d @ np.linalg.inv(np.cov(a, rowvar=False)) @ d.T).item()
    assert rec.distances(x)[0, 0] == pytest.approx(expected)
    test_a = rng.multivariate_normal([0, 0], cov, 100)
    test_b = rng.multivariate_normal([3, 0], 0.5 * cov, 100)
    acc = np.mean(np.r_[rec.predict(test_a) == "a", rec.predict(test_b) == "b"])
    assert acc > 0.95
    with pytest.raises(InputError):
        tmhi.fit_pose_recogniser(np.zeros((3, 2)), ["a", "a", "b"])


def test_pose_recogniser_on_held_out_frames():
    jp = mocaplib.forward_kinematics(mocaplib.load_trial("86_01"))
    labels = mocaplib.load_labels("86_01")
    views = [render_silhouettes(jp, view=v) for v in ("side", "front")]
    ev = tmhi.evaluate_pose_recogniser(views, labels)
    assert ev.n_test == 333 and ev.n_train == 662
    assert ev.chance == pytest.approx(0.459, abs=0.005)
    assert ev.accuracy == pytest.approx(0.859, abs=0.03)  # measured 0.859
    assert all(v > 0.5 for v in ev.per_class_recall.values())
    side = tmhi.evaluate_pose_recogniser(views[0], labels)
    assert side.accuracy == pytest.approx(0.700, abs=0.03)  # one view: measured 0.700


def test_separability_measure():
    labels = mocaplib.load_labels("86_01")
    src = np.arange(1, labels.n_frames + 1)
    levels = {"walk": 0.0, "jump": 3.0, "punch": 1.0, "leg_kick": 2.0}
    step = np.array([levels[b] for b in labels.frame_labels()])
    s = tmhi.behaviour_separability(step, src, labels, fps=120)
    assert s.eta_squared > 0.95 and s.transition_auc > 0.9
    noise = np.random.default_rng(0).normal(size=src.size)
    s0 = tmhi.behaviour_separability(noise, src, labels, fps=120)
    # smoothing over 1 s leaves ~38 independent values in 86_01, so chance eta^2 is ~3/38 = 0.08
    assert s0.eta_squared < 0.15 and abs(s0.transition_auc - 0.5) < 0.1
    assert s0.eta_squared_shifted < 0.15 and s.eta_squared_shifted < 0.5


def test_bad_inputs():
    with pytest.raises(InputError):
        tmhi.TMHIParams(min_delta=0.5, max_delta=0.1)
    with pytest.raises(InputError):
        tmhi.run_tmhi(np.zeros((3, 8, 8)), [0, 0, 1])
    with pytest.raises(InputError):
        tmhi.run_tmhi(np.zeros((3, 8, 8)))
    with pytest.raises(InputError):
        tmhi.run_tmhi(np.zeros((3, 8, 8)), [0, 1, 2], backend="cuda")


def test_segmentation_steps_seeds_fills_and_size_test():
    frames, t = moving_squares(n=10, size=(96, 64), shifts=((1, 0), (0, 1)), starts=((5, 5), (60, 5)))
    r = tmhi.run_tmhi(frames, t, keep_images=True)
    steps = tmhi.segmentation_steps(r, 9, frames[9])
    # step 1: the boundary is on the silhouette; step 2: seeds carry the previous stamp, outside it
    assert steps.boundary.any() and not (steps.boundary & ~frames[9]).any()
    assert steps.seeds.any() and not (steps.seeds & frames[9]).any()
    assert np.all(steps.history[steps.seeds] == np.float32(r.clock[8]))
    # the kept regions are exactly the fills at least min_region_area large, and segment_motion's
    kept = [a for a in steps.fill_areas if a >= r.params.min_region_area]
    assert sorted(reg.area for reg in steps.regions) == sorted(kept)
    assert [reg.area for reg in steps.regions] == [reg.area for reg in tmhi.segment_motion(r, 9, frames[9])]
    assert not steps.zeroed.any()  # nothing small here ...
    strict = tmhi.run_tmhi(frames, t, keep_images=True, params=tmhi.TMHIParams(min_region_area=10_000))
    big = tmhi.segmentation_steps(strict, 9, frames[9])
    assert big.regions == () and big.zeroed.sum() == sum(big.fill_areas) > 0  # ... everything zeroed here


def test_difference_images():
    frames, _ = moving_squares(n=3, shifts=((1, 0),), starts=((5, 5),))
    diff = tmhi.difference_images(frames)
    assert not diff[0].any()
    np.testing.assert_array_equal(diff[1], frames[1] ^ frames[0])
    with pytest.raises(InputError):
        tmhi.difference_images(np.zeros((4, 4)))


def test_median_distances_put_each_class_nearest_its_own_model():
    rng = np.random.default_rng(0)
    x = np.vstack([rng.normal(0, 1, (50, 3)), rng.normal(8, 1, (50, 3))])
    y = np.array(["a"] * 50 + ["b"] * 50, dtype=object)
    rec = tmhi.fit_pose_recogniser(x, y)
    ev = tmhi.PoseEvaluation(recogniser=rec, accuracy=1.0, chance=0.5, n_train=100, n_test=100,
                             confusion=np.zeros((2, 2), int), per_class_recall={}, test_index=np.arange(100),
                             predicted=rec.predict(x), truth=y, test_features=x)
    d = ev.median_distances()
    assert d.shape == (2, 2) and d[0, 0] < 3 and d[1, 1] < 3 and d[0, 1] > 5 and d[1, 0] > 5
