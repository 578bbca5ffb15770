"""Absolute trajectory error: the closed-form alignment and the RMSE after it."""

from __future__ import annotations

import numpy as np
import pytest
from testpaths import INTEL_LOG, INTEL_REFERENCE

from davinci.eval import align_rigid_2d, ate_rmse, similarity_scale
from davinci.io import open_scan_stream
from davinci.io.trajectory import read_trajectory


def rigidly_moved(trajectory: np.ndarray, x: float, y: float, theta: float) -> np.ndarray:
    moved = trajectory.copy()
    cos, sin = np.cos(theta), np.sin(theta)
    moved[:, 1] = cos * trajectory[:, 1] - sin * trajectory[:, 2] + x
    moved[:, 2] = sin * trajectory[:, 1] + cos * trajectory[:, 2] + y
    moved[:, 3] = trajectory[:, 3] + theta
    return moved


def svd_alignment(points: np.ndarray, targets: np.ndarray) -> tuple[float, float, float]:
    """Umeyama's SVD solution without scale, as an independent check of the 2-D closed form."""
    p_mean, q_mean = points.mean(axis=0), targets.mean(axis=0)
    u, _, vt = np.linalg.svd((targets - q_mean).T @ (points - p_mean))
    reflection = np.diag([1.0, np.sign(np.linalg.det(u @ vt))])
    rotation = u @ reflection @ vt
    translation = q_mean - rotation @ p_mean
    return translation[0], translation[1], float(np.arctan2(rotation[1, 0], rotation[0, 0]))


@pytest.fixture(scope="module")
def reference() -> np.ndarray:
    return read_trajectory(INTEL_REFERENCE)


def test_reference_against_itself_is_zero(reference: np.ndarray) -> None:
    score = ate_rmse(reference, reference)
    assert score.rmse == 0.0
    assert (score.count, score.skipped) == (910, 0)


def test_a_rigidly_moved_trajectory_aligns_back_exactly(reference: np.ndarray) -> None:
    moved = rigidly_moved(reference, 4.0, -7.5, 2.5)
    score = ate_rmse(moved, reference)
    assert score.rmse == pytest.approx(0.0, abs=1e-9)
    # Aligning moved onto reference undoes the motion.
    back = rigidly_moved(moved, *score.alignment)
    np.testing.assert_allclose(back[:, 1:3], reference[:, 1:3], atol=1e-9)


def test_closed_form_matches_the_svd_solution() -> None:
    rng = np.random.default_rng(3)
    points = rng.normal(size=(50, 2)) * 10
    targets = points @ np.array([[0.2, -0.98], [0.98, 0.2]]) + rng.normal(size=(50, 2))
    np.testing.assert_allclose(align_rigid_2d(points, targets), svd_alignment(points, targets))


def test_alignment_has_no_scale() -> None:
    trajectory = np.array([[0.0, -1.0, 0.0, 0.0], [1.0, 1.0, 0.0, 0.0]])
    reference = np.array([[0.0, -2.0, 0.0, 0.0], [1.0, 2.0, 0.0, 0.0]])
    assert ate_rmse(trajectory, reference).rmse == pytest.approx(1.0)


def test_similarity_scale_finds_a_shrunk_trajectory(reference: np.ndarray) -> None:
    """A path 0.3 % too small (about a point off its centre), then rotated and shifted: the
    similarity fit's scale says so, to the rounding; a rigidly moved path has scale 1."""
    shrunk = reference.copy()
    shrunk[:, 1:3] = (reference[:, 1:3] - (4.0, -2.0)) * 0.997
    moved = rigidly_moved(shrunk, 1.5, -3.0, 0.7)
    assert similarity_scale(moved, reference) == pytest.approx(1 / 0.997, abs=1e-12)
    assert similarity_scale(rigidly_moved(reference, 1.5, -3.0, 0.7), reference) == (
        pytest.approx(1.0, abs=1e-12)
    )
    # Noise on the positions does not bias it by more than its own size allows.
    noisy = moved.copy()
    noisy[:, 1:3] += np.random.default_rng(0).normal(0, 0.05, (len(moved), 2))
    assert similarity_scale(noisy, reference) == pytest.approx(1 / 0.997, abs=5e-4)


def test_raw_odometry_is_far_off_even_after_alignment(reference: np.ndarray) -> None:
    stream = open_scan_stream(INTEL_LOG)
    odometry = np.column_stack((stream.stamps(), stream.odom_poses()))
    score = ate_rmse(odometry, reference)
    unaligned = np.sqrt(np.mean(np.sum((odometry[:, 1:3] - reference[:, 1:3]) ** 2, axis=1)))
    assert score.count == 910
    assert 1.0 < score.rmse <= unaligned


def test_poses_without_a_reference_pose_are_skipped(reference: np.ndarray) -> None:
    trajectory = reference.copy()
    trajectory[::2, 0] += 0.5  # half the stamps no longer match any reference pose
    trajectory[::2, 1:3] += 50.0  # and would dominate the error if they were scored
    score = ate_rmse(trajectory, reference)
    assert (score.count, score.skipped) == (455, 455)
    assert score.rmse == pytest.approx(0.0, abs=1e-9)


def test_fewer_than_two_matches_is_an_error(reference: np.ndarray) -> None:
    with pytest.raises(ValueError, match="only 1 of 1 trajectory poses"):
        ate_rmse(reference[:1], reference)
    with pytest.raises(ValueError, match="reference must be"):
        ate_rmse(reference, reference[:, :3])
