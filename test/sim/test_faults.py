"""The suite's sensor faults: wheel slip, bumps, reversing, range-dependent noise and clutter,
each visible with exactly its configured size."""

from __future__ import annotations

import math

import numpy as np
import pytest

from davinci.io.stream import normalize_angle
from davinci.sim.laser import BeamNoise, sample_beam_model
from davinci.sim.odometry import OdometryErrors, relative_motion, sample_odometry

EXACT = OdometryErrors(0, 0, 0, 0, 0, 0, 0)
QUIET_LASER = BeamNoise(sigma=0.0, p_short=0.0, p_max=0.0, p_rand=0.0)


def straight_line(length: float, steps: int) -> np.ndarray:
    s = np.linspace(0.0, length, steps + 1)
    return np.column_stack([s, np.zeros_like(s), np.zeros_like(s)])


def path_length(poses: np.ndarray) -> float:
    return float(np.hypot(*np.diff(poses[:, :2], axis=0).T).sum())


def test_scale_error_shows_as_the_ratio_of_odometry_to_true_path_length() -> None:
    t = np.linspace(0, 60, 2401)
    truth = np.column_stack([t, 3 * np.sin(t / 5), np.arctan2(0.6 * np.cos(t / 5), 1.0)])
    for scale in (-0.03, 0.01, 0.02):
        errors = OdometryErrors(scale, 0, 0, 0.01, 0.001, 0.01, 0.001)
        odometry = sample_odometry(truth, errors, np.random.default_rng(3))
        assert path_length(odometry) / path_length(truth) == pytest.approx(1 + scale, abs=6e-3)


def test_slip_adds_its_fraction_over_its_length_and_nothing_elsewhere() -> None:
    truth = straight_line(200.0, 4000)
    errors = OdometryErrors(0, 0, 0, 0, 0, 0, 0, slip_rate=0.02, slip_length=1.0, slip_fraction=0.3)
    odometry = sample_odometry(truth, errors, np.random.default_rng(5))
    steps = np.diff(odometry[:, 0])
    slipping = ~np.isclose(steps, 0.05)
    np.testing.assert_allclose(steps[slipping], 0.05 * 1.3)
    # About 4 episodes of 1 m (20 steps) each over 200 m, each 0.3 m too long.
    episodes = np.count_nonzero(np.diff(slipping.astype(int)) == 1) + int(slipping[0])
    assert 1 <= episodes <= 10
    assert 20 * episodes - 20 <= slipping.sum() <= 20 * episodes
    assert odometry[-1, 0] - 200.0 == pytest.approx(0.3 * 0.05 * slipping.sum(), rel=1e-9)
    np.testing.assert_allclose(odometry[:, 1:], 0.0, atol=1e-12)


def test_a_bump_offsets_every_later_pose_by_its_jolt() -> None:
    truth = straight_line(100.0, 2000)
    errors = OdometryErrors(
        0, 0, 0, 0, 0, 0, 0, bump_rate=0.03, bump_translation=0.04, bump_rotation=math.radians(2)
    )
    odometry = sample_odometry(truth, errors, np.random.default_rng(11))
    heading_jumps = np.abs(normalize_angle(np.diff(odometry[:, 2])))
    bumps = np.flatnonzero(heading_jumps > 1e-9)
    assert 1 <= len(bumps) <= 10
    np.testing.assert_allclose(heading_jumps[bumps], math.radians(2), atol=1e-9)
    # At the first bump the position jumps by the jolt's 4 cm on top of the 5 cm step.
    first = bumps[0]
    jump = odometry[first + 1, :2] - odometry[first, :2] - [0.05, 0.0]
    assert np.hypot(*jump) == pytest.approx(0.04, abs=1e-9)
    # Before it the odometry is exact; after it, off by a constant heading until the next bump.
    np.testing.assert_allclose(odometry[: first + 1], truth[: first + 1], atol=1e-9)


def test_reversing_is_a_small_rotation_and_a_negative_translation() -> None:
    backwards = straight_line(10.0, 100)[::-1].copy()
    rot1, trans, rot2 = relative_motion(backwards)
    np.testing.assert_allclose(trans, -0.1)
    np.testing.assert_allclose(rot1, 0.0, atol=1e-12)
    np.testing.assert_allclose(rot2, 0.0, atol=1e-12)
    # So rotational noise that grows with the turns leaves a reversing robot's heading alone.
    noisy = OdometryErrors(0, 0, 0, alpha1=0.05, alpha2=0, alpha3=0, alpha4=0)
    odometry = sample_odometry(backwards, noisy, np.random.default_rng(0))
    np.testing.assert_allclose(odometry, backwards, atol=1e-9)


def test_range_noise_grows_with_the_range() -> None:
    noise = BeamNoise(sigma=0.01, sigma_per_metre=0.004, p_short=0, p_max=0, p_rand=0)
    rng = np.random.default_rng(2)
    for true_range in (1.0, 10.0, 25.0):
        readings = sample_beam_model(np.full(100_000, true_range), 30.0, noise, rng)
        assert readings.std() == pytest.approx(0.01 + 0.004 * true_range, rel=0.02)
        assert readings.mean() == pytest.approx(true_range, abs=2e-3)


def test_clutter_cuts_runs_of_neighbouring_beams_at_one_range() -> None:
    angles = -math.pi / 2 + math.pi / 180 * np.arange(180)
    walls = np.full((2000, 180), 12.0)
    clutter = BeamNoise(
        sigma=0, p_short=0, p_max=0, p_rand=0, clutter_objects=1.0, clutter_size=0.5,
        clutter_range=6.0,
    )  # fmt: skip
    readings = sample_beam_model(walls, 30.0, clutter, np.random.default_rng(4), angles)
    short = readings < 12.0
    assert (readings[short] >= 0.3).all() and (readings[short] <= 6.0).all()
    # About one obstacle per scan: the scans with none are close to e^-1 of all.
    assert (~short.any(axis=1)).mean() == pytest.approx(math.exp(-1), abs=0.04)
    # An obstacle 0.5 m wide at d metres covers about 2 atan(0.25 / d) of the scan, all at d.
    lone = [
        row
        for row in range(len(readings))
        if len(np.unique(readings[row][short[row]])) == 1 and not short[row, [0, -1]].any()
    ]
    for row in lone[:50]:
        d = readings[row][short[row]][0]
        width = 2 * math.degrees(math.atan(0.25 / d))
        assert abs(short[row].sum() - width) <= 2.5
    assert len(lone) > 300
    # Without clutter the same draws leave every wall reading alone.
    plain = sample_beam_model(walls, 30.0, QUIET_LASER, np.random.default_rng(4), angles)
    assert (plain == 12.0).all()


def test_clutter_needs_the_beam_angles() -> None:
    noise = BeamNoise(clutter_objects=1.0)
    with pytest.raises(ValueError, match="clutter needs the beam angles"):
        sample_beam_model(np.full(10, 5.0), 30.0, noise, np.random.default_rng(0))


@pytest.mark.parametrize("field", ["slip_rate", "bump_translation", "bump_rotation"])
def test_negative_fault_sizes_are_refused(field: str) -> None:
    with pytest.raises(ValueError, match="odometry errors"):
        OdometryErrors(**{field: -0.1})
