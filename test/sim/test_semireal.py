"""Semi-real runs: real scans kept, odometry synthesised from the corrected poses with faults."""

from __future__ import annotations

import numpy as np
import pytest
from testpaths import INTEL_LOG, INTEL_REFERENCE

from davinci.eval.poses import match_stamps
from davinci.io import open_scan_stream
from davinci.io.stream import normalize_angle
from davinci.io.trajectory import read_trajectory
from davinci.sim.odometry import OdometryErrors
from davinci.sim.semireal import turn_drive_turn, with_synthetic_odometry

EXACT = OdometryErrors(0, 0, 0, 0, 0, 0, 0)


@pytest.fixture(scope="module")
def intel() -> tuple:
    stream = open_scan_stream(INTEL_LOG)[:300]
    reference = read_trajectory(INTEL_REFERENCE)
    partner = match_stamps(stream.stamps(), reference[:, 0], 1e-3)
    assert (partner >= 0).all()
    return stream, np.column_stack([stream.stamps(), reference[partner, 1:]])


def test_the_path_between_poses_passes_through_each_of_them() -> None:
    poses = np.array([[0, 0, 0], [1, 0.5, 1.2], [0.5, 0.4, -2.5], [0.5, 0.4, 2.0], [-1, 0, 0.1]])
    path, at_pose = turn_drive_turn(poses, np.array([2, 5, 1, 3]))
    np.testing.assert_allclose(path[at_pose, :2], poses[:, :2], atol=1e-12)
    np.testing.assert_allclose(normalize_angle(path[at_pose, 2] - poses[:, 2]), 0, atol=1e-12)
    # Every step either turns on the spot or drives straight along the heading (or reversing).
    step = np.diff(path, axis=0)
    moving = np.hypot(step[:, 0], step[:, 1]) > 1e-12
    heading = path[:-1, 2][moving]
    sideways = -np.sin(heading) * step[moving, 0] + np.cos(heading) * step[moving, 1]
    np.testing.assert_allclose(sideways, 0, atol=1e-12)
    np.testing.assert_allclose(normalize_angle(step[moving, 2]), 0, atol=1e-12)


def test_exact_odometry_is_the_truth_and_the_scans_are_kept(intel: tuple) -> None:
    stream, truth = intel
    synthetic = with_synthetic_odometry(stream, truth, EXACT, np.random.default_rng(0))
    np.testing.assert_allclose(synthetic.odom_poses()[:, :2], truth[:, 1:3], atol=1e-9)
    np.testing.assert_allclose(
        normalize_angle(synthetic.odom_poses()[:, 2] - truth[:, 3]), 0, atol=1e-9
    )
    for kept, real in zip(synthetic, stream, strict=True):
        assert kept.stamp == real.stamp
        np.testing.assert_array_equal(kept.ranges, real.ranges)


def test_a_scale_error_stretches_the_synthetic_odometry(intel: tuple) -> None:
    stream, truth = intel
    errors = OdometryErrors(0.03, 0, 0, 0.01, 0.001, 0.01, 0.001)
    synthetic = with_synthetic_odometry(stream, truth, errors, np.random.default_rng(1))
    true_length = np.hypot(*np.diff(truth[:, 1:3], axis=0).T).sum()
    # Scan to scan the turn-drive-turn path is as long as the chord between the true poses.
    assert synthetic.distance_travelled() / true_length == pytest.approx(1.03, abs=0.01)
    # The same seed gives the same odometry; another seed other noise.
    again = with_synthetic_odometry(stream, truth, errors, np.random.default_rng(1))
    np.testing.assert_array_equal(again.odom_poses(), synthetic.odom_poses())
    other = with_synthetic_odometry(stream, truth, errors, np.random.default_rng(2))
    assert not np.allclose(other.odom_poses(), synthetic.odom_poses())


def test_the_truth_must_be_one_pose_per_scan(intel: tuple) -> None:
    stream, truth = intel
    with pytest.raises(ValueError, match=r"one stamp x y theta row per scan \(300\)"):
        with_synthetic_odometry(stream, truth[:-1], EXACT, np.random.default_rng(0))
