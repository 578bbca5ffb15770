"""Online odometry calibration: the regression recovers a robot's systematic odometry error."""

import numpy as np
import pytest

from davinci.slam.odometry_calibration import OdometryCalibration, matched_increment

ALPHAS = (0.01, 0.0025, 0.0025, 0.01)


def drive(steps: int, rng: np.random.Generator) -> np.ndarray:
    """(steps, 3) true (rot1, trans, rot2) of an indoor robot: 0.2 m steps, turns now and then."""
    trans = rng.uniform(0.0, 0.3, steps)
    turning = rng.random(steps) < 0.2
    rot1 = np.where(turning, rng.normal(0.0, 0.3, steps), rng.normal(0.0, 0.01, steps))
    rot2 = np.where(turning, rng.normal(0.0, 0.3, steps), rng.normal(0.0, 0.01, steps))
    return np.column_stack([rot1, trans, rot2])


def as_odometry(true: np.ndarray, scale_error: float, turn_error: float, drift: float):
    """The odometry a robot with these systematic errors reports (davinci.sim.odometry's model)."""
    trans = true[:, 1] * (1 + scale_error)
    rot1 = true[:, 0] * (1 + turn_error) + drift * trans / 2
    rot2 = true[:, 2] * (1 + turn_error) + drift * trans / 2
    return np.column_stack([rot1, trans, rot2])


@pytest.mark.parametrize(
    ("scale_error", "turn_error", "drift"), [(0.02, 0.01, 0.003), (-0.02, -0.015, -0.002)]
)
def test_recovers_a_known_scale_turn_scale_and_heading_drift(scale_error, turn_error, drift):
    rng = np.random.default_rng(4)
    true = drive(800, rng)
    odometry = as_odometry(true, scale_error, turn_error, drift)
    calibration = OdometryCalibration.uncalibrated()
    for truth, reported in zip(true, odometry, strict=True):
        # The matcher's view of the step: the truth, give or take a few millimetres.
        matched = truth + rng.normal(0.0, 0.003, 3)
        calibration.observe(tuple(reported), matched[1], matched[0] + matched[2], ALPHAS)
    scale, turn_scale, heading_drift = calibration.estimate
    assert scale == pytest.approx(1 / (1 + scale_error), abs=0.002)
    assert turn_scale == pytest.approx(1 / (1 + turn_error), abs=0.003)
    expected_drift = -drift / ((1 + turn_error) * (1 + scale_error))
    assert heading_drift == pytest.approx(expected_drift, abs=0.0005)
    # Corrected, a 10 m straight run is a 10 m run with the heading it really kept.
    rot1, trans, rot2 = calibration.corrected((drift * 10.2 / 2, 10.0 * (1 + scale_error), 0.0))
    assert trans == pytest.approx(10.0, abs=0.02)


def test_without_evidence_the_robot_counts_as_calibrated():
    calibration = OdometryCalibration.uncalibrated()
    np.testing.assert_allclose(calibration.estimate, [1.0, 1.0, 0.0])
    assert calibration.corrected((0.1, 0.2, -0.1)) == pytest.approx((0.1, 0.2, -0.1))


def test_a_turn_on_the_spot_says_nothing_about_the_distance_scale():
    calibration = OdometryCalibration.uncalibrated()
    for _ in range(200):
        calibration.observe((0.0, 0.0, 0.5), 0.003, 0.49, ALPHAS)
    scale, turn_scale, _ = calibration.estimate
    assert scale == pytest.approx(1.0, abs=1e-3)
    assert turn_scale == pytest.approx(0.98, abs=2e-3)


def test_the_state_round_trips_through_a_record_array():
    calibration = OdometryCalibration.uncalibrated()
    calibration.observe((0.1, 0.3, 0.0), 0.31, 0.1, ALPHAS)
    restored = OdometryCalibration.from_array(calibration.to_array())
    np.testing.assert_array_equal(restored.estimate, calibration.estimate)
    with pytest.raises(ValueError, match="12 values"):
        OdometryCalibration.from_array(np.zeros(3))


def test_the_matched_increment_is_measured_along_the_direction_of_travel():
    before = np.array([[1.0, 1.0, np.pi / 2]])
    after = np.array([[1.0, 1.5, np.pi / 2 + 0.1]])
    along, turn = matched_increment(before, after, (0.0, 0.5, 0.1))
    assert along[0] == pytest.approx(0.5)
    assert turn[0] == pytest.approx(0.1)
    # Reverse driving: negative translation, negative along.
    along, _ = matched_increment(before, np.array([[1.0, 0.5, np.pi / 2]]), (0.0, -0.5, 0.0))
    assert along[0] == pytest.approx(-0.5)
