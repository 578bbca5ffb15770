"""Online odometry calibration: the regression recovers a robot's systematic odometry error."""

import numpy as np
import pytest

from davinci.backends import get_backend
from davinci.eval import ate_rmse
from davinci.pipeline.single import run_mapping
from davinci.sim import simulate
from davinci.sim.odometry import OdometryErrors
from davinci.slam.config import SlamConfig
from davinci.slam.odometry_calibration import (
    GATE_STD,
    OdometryCalibration,
    matched_evidence,
    particle_increments,
)

PARTICLES = 30
ALPHAS = SlamConfig().alphas


def observe_match(calibration, reported, truth, rng, spread=0.002, alphas=ALPHAS):
    """Fold in a step whose particles the matcher all brought to ``truth`` (rot1, trans, rot2),
    give or take ``spread``, from motion samples (1 cm, 0.01 rad) round the corrected
    ``reported`` odometry."""
    reported = tuple(reported)
    rot1, trans, rot2 = calibration.corrected(reported)
    sampled = (
        trans + rng.normal(0.0, 0.01, PARTICLES),
        rot1 + rot2 + rng.normal(0.0, 0.01, PARTICLES),
    )
    matched = (
        truth[1] + rng.normal(0.0, spread, PARTICLES),
        truth[0] + truth[2] + rng.normal(0.0, spread, PARTICLES),
    )
    calibration.observe(reported, sampled, matched, alphas)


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
        observe_match(calibration, reported, truth, rng)
    scale, turn_scale, heading_drift = calibration.estimate
    assert scale == pytest.approx(1 / (1 + scale_error), abs=0.002)
    assert turn_scale == pytest.approx(1 / (1 + turn_error), abs=0.003)
    expected_drift = -drift / ((1 + turn_error) * (1 + scale_error))
    assert heading_drift == pytest.approx(expected_drift, abs=0.0005)
    # Corrected, a 10 m straight run is a 10 m run with the heading it really kept.
    reported = 10.0 * (1 + scale_error)
    rot1, trans, rot2 = calibration.corrected(
        (drift * reported / 2, reported, drift * reported / 2)
    )
    assert trans == pytest.approx(10.0, abs=0.02)
    assert rot1 + rot2 == pytest.approx(0.0, abs=0.005)


def test_without_evidence_the_robot_counts_as_calibrated():
    calibration = OdometryCalibration.uncalibrated()
    np.testing.assert_allclose(calibration.estimate, [1.0, 1.0, 0.0])
    assert calibration.corrected((0.1, 0.2, -0.1)) == pytest.approx((0.1, 0.2, -0.1))


def test_wheel_slips_do_not_drag_the_learnt_scale():
    # 2 % long odometry and, on 3 % of the steps, a slip reporting 30 % more than was driven:
    # the scale to learn is the wheels', the slips are faults the matcher corrects where they are.
    rng = np.random.default_rng(8)
    true = drive(1500, rng)
    odometry = as_odometry(true, 0.02, 0.0, 0.0)
    slipping = rng.random(len(true)) < 0.03
    odometry[:, 1] *= np.where(slipping, 1.3, 1.0)
    calibration = OdometryCalibration.uncalibrated()
    for truth, reported in zip(true, odometry, strict=True):
        observe_match(calibration, reported, truth, rng)
    # Least squares would learn the mean, 1 / (1.02 * (1 + 0.3 * 0.03)) = 0.971.
    assert calibration.estimate[0] == pytest.approx(1 / 1.02, abs=0.003)


def test_a_parameter_is_applied_only_once_its_posterior_is_narrow():
    calibration, rng = OdometryCalibration.uncalibrated(), np.random.default_rng(9)
    # A few turns in one room: the turn scale is seen off by 5 %, not yet surely.
    for _ in range(3):
        observe_match(calibration, (0.0, 0.2, 0.5), (0.0, 0.2, 0.475), rng)
    turn_std = np.sqrt(np.linalg.inv(calibration.information)[1, 1])
    assert turn_std > GATE_STD[1]
    assert calibration.applied[0] == calibration.estimate[0]  # the distance scale at once
    assert calibration.estimate[1] < 0.99
    assert calibration.applied[1] == 1.0
    for _ in range(300):  # turns and straight runs: the turn scale apart from the drift
        observe_match(calibration, (0.0, 0.2, 0.5), (0.0, 0.2, 0.475), rng)
        observe_match(calibration, (0.0, 0.2, 0.0), (0.0, 0.2, 0.0), rng)
    assert calibration.applied[1] == pytest.approx(0.95, abs=0.005)


def test_a_turn_on_the_spot_says_nothing_about_the_distance_scale():
    calibration, rng = OdometryCalibration.uncalibrated(), np.random.default_rng(5)
    for _ in range(200):
        observe_match(calibration, (0.0, 0.0, 0.5), (0.0, 0.003, 0.49), rng)
    scale, turn_scale, _ = calibration.estimate
    assert scale == pytest.approx(1.0, abs=1e-3)
    assert turn_scale == pytest.approx(0.98, abs=2e-3)


def test_the_state_round_trips_through_a_record_array():
    calibration = OdometryCalibration.uncalibrated()
    observe_match(calibration, (0.1, 0.3, 0.0), (0.1, 0.31, 0.0), np.random.default_rng(6))
    restored = OdometryCalibration.from_array(calibration.to_array())
    np.testing.assert_array_equal(restored.estimate, calibration.estimate)
    np.testing.assert_array_equal(restored.noise.factors, calibration.noise.factors)
    with pytest.raises(ValueError, match="24 values"):
        OdometryCalibration.from_array(np.zeros(3))


def test_where_the_matcher_leaves_the_sampled_spread_it_says_nothing():
    # A featureless corridor: the particles end where the motion model put them along it.
    # The hill climber still shuffles them a little, independently of where they were sampled.
    rng = np.random.default_rng(7)
    sampled = 0.2 + rng.normal(0.0, 0.01, PARTICLES)
    matched = sampled + rng.normal(0.0, 0.005, PARTICLES)
    assert matched_evidence(sampled, matched)[1] < 0.5 / 0.01**2
    # A room: they all agree to 2 mm on 0.21 m, which is what the matcher says, nearly alone.
    matched = 0.21 + rng.normal(0.0, 0.002, PARTICLES)
    mean, precision = matched_evidence(sampled, matched)
    assert mean == pytest.approx(0.21, abs=0.002)
    assert precision > 10 / 0.01**2


def test_the_matched_increment_is_measured_along_the_direction_of_travel():
    before = np.array([[1.0, 1.0, np.pi / 2]])
    after = np.array([[1.0, 1.5, np.pi / 2 + 0.1]])
    along, turn = particle_increments(before, after, (0.0, 0.5, 0.1))
    assert along[0] == pytest.approx(0.5)
    assert turn[0] == pytest.approx(0.1)
    # Reverse driving: negative translation, negative along.
    along, _ = particle_increments(before, np.array([[1.0, 0.5, np.pi / 2]]), (0.0, -0.5, 0.0))
    assert along[0] == pytest.approx(-0.5)


def test_a_corridor_run_with_2_percent_long_odometry_learns_the_scale_and_stays_closed():
    # The corridor loop's first 37 m: two corridor legs and a corner.
    simulation = simulate("corridor-loop", 0, route_fraction=0.3, odometry=OdometryErrors(0.02))
    errors, learnt = {}, {}
    for calibrated in (True, False):
        config = SlamConfig(particles=30, seed=0, odometry_calibration=calibrated)
        result = run_mapping(simulation.stream, config, get_backend("local"))
        errors[calibrated] = ate_rmse(result.trajectory, simulation.truth).rmse
        learnt[calibrated] = result.report["odometry_calibration"]["distance_scale"]
    assert learnt[False] == 1.0  # off: the odometry as reported
    assert learnt[True] == pytest.approx(1 / 1.02, abs=0.008)
    # On this short route the matcher sees the scale as well (path scale 1.002 calibrated,
    # 1.001 not, seed 0): the ATE of either is 1.5-2.6 cm over seeds 0-2 and which is lower
    # is chance; the calibration's gain is in long corridors (docs/slam.md, the suite).
    assert errors[True] < 0.03
