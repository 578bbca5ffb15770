"""Simulated wheel odometry: the true motion as badly calibrated, noisy wheel encoders report it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from davinci.io.stream import normalize_angle


@dataclass(frozen=True)
class OdometryErrors:
    """Systematic and random odometry errors.

    Systematic (the same every step, so they accumulate into drift): the reported distance is off by
    the fraction ``scale_error`` (wrong wheel diameter), reported turns by the fraction
    ``turn_scale_error`` (wrong wheel base), and the heading creeps by ``heading_drift`` radians per
    metre driven (unequal wheels). Random: the noise of Probabilistic Robotics Table 5.6 with
    parameters ``alpha1..alpha4`` on each motion increment.

    Faults (episodes at random places, ``slip_rate`` and ``bump_rate`` per metre driven; both 0 by
    default): during a wheel slip, for ``slip_length`` metres, the wheels spin and the reported
    distance is ``1 + slip_fraction`` times the true one; at a bump (a threshold, a cable) the
    reported motion of one encoder step differs from the true one by a jolt of
    ``bump_translation`` metres in a random direction and ``bump_rotation`` radians either way
    (the robot pivots or hops and the encoders miss it), so every reported pose after it is off
    by that jolt.
    """

    scale_error: float = 0.01
    turn_scale_error: float = 0.01
    heading_drift: float = 0.001
    alpha1: float = 0.01
    alpha2: float = 0.001
    alpha3: float = 0.01
    alpha4: float = 0.001
    slip_rate: float = 0.0
    slip_length: float = 1.0
    slip_fraction: float = 0.0
    bump_rate: float = 0.0
    bump_translation: float = 0.0
    bump_rotation: float = 0.0

    def __post_init__(self) -> None:
        if min(self.alpha1, self.alpha2, self.alpha3, self.alpha4) < 0:
            raise ValueError(f"odometry errors: alpha1..alpha4 must be >= 0, got {self}")
        faults = ("slip_rate", "slip_length", "bump_rate", "bump_translation", "bump_rotation")
        if min(getattr(self, name) for name in faults) < 0 or self.slip_fraction <= -1:
            raise ValueError(
                f"odometry errors: {', '.join(faults)} must be >= 0 and slip_fraction > -1, "
                f"got {self}"
            )


def relative_motion(poses: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(rot1, trans, rot2)`` of each step between the (T, 3) poses (Table 5.5 lines 2-4).

    A step that moves backwards (direction of travel more than 90 degrees off the heading) gets a
    negative ``trans`` and the small ``rot1`` of a robot reversing, not a half turn and back:
    otherwise the noise of Table 5.6, which grows with the rotations, would treat reversing as
    spinning round twice.
    """
    delta = np.diff(poses, axis=0)
    trans = np.hypot(delta[:, 0], delta[:, 1])
    # For a step with no translation the direction of travel is undefined: put the turn in rot2.
    direction = np.where(trans > 1e-12, np.arctan2(delta[:, 1], delta[:, 0]), poses[:-1, 2])
    rot1 = normalize_angle(direction - poses[:-1, 2])
    backwards = np.abs(rot1) > np.pi / 2
    rot1 = np.where(backwards, normalize_angle(rot1 + np.pi), rot1)
    trans = np.where(backwards, -trans, trans)
    rot2 = normalize_angle(delta[:, 2] - rot1)
    return rot1, trans, rot2


def sample_odometry(
    true_poses: np.ndarray, errors: OdometryErrors, rng: np.random.Generator
) -> np.ndarray:
    """(T, 3) odometry poses for the (T, 3) true poses, starting at the first true pose.

    The true step between consecutive poses is decomposed into ``rot1, trans, rot2``, corrupted by
    the systematic errors, then by the noise of Table 5.6 lines 5-7 (variance
    ``alpha1 rot^2 + alpha2 trans^2`` on the rotations,
    ``alpha3 trans^2 + alpha4 (rot1^2 + rot2^2)`` on the translation), and chained up into poses
    as in Table 5.6 lines 8-10. The noise is applied
    in the forward direction (true motion to reported motion); its form is the same. Slips scale
    the reported distance of the steps they cover; a bump is the inverse of its jolt added to the
    reported motion of its step.
    """
    rot1, trans, rot2 = relative_motion(true_poses)
    # The faults are drawn after the Table 5.6 noise, so that without them the stream is unchanged.
    noise = rng.standard_normal((3, len(trans)))
    travelled = np.concatenate([[0.0], np.cumsum(np.abs(trans))])
    slipping = _slip_steps(travelled, errors, rng)
    bumps = _bumps(travelled, errors, rng)
    trans = trans * (1 + errors.scale_error) * np.where(slipping, 1 + errors.slip_fraction, 1.0)
    rot1 = rot1 * (1 + errors.turn_scale_error) + errors.heading_drift * trans / 2
    rot2 = rot2 * (1 + errors.turn_scale_error) + errors.heading_drift * trans / 2
    rot1_std = np.sqrt(errors.alpha1 * rot1**2 + errors.alpha2 * trans**2)
    trans_std = np.sqrt(errors.alpha3 * trans**2 + errors.alpha4 * (rot1**2 + rot2**2))
    rot2_std = np.sqrt(errors.alpha1 * rot2**2 + errors.alpha2 * trans**2)
    rot1 = rot1 + rot1_std * noise[0]
    trans = trans + trans_std * noise[1]
    rot2 = rot2 + rot2_std * noise[2] - bumps[:, 2]
    # Chain the steps: theta before each step is the start heading plus all earlier turns.
    heading_before = true_poses[0, 2] + np.concatenate([[0.0], np.cumsum(rot1 + rot2)[:-1]])
    travel = heading_before + rot1
    cos, sin = np.cos(heading_before), np.sin(heading_before)
    # The jolt's translation, given in the robot's frame at its step, is missing from the report.
    missing_x = cos * bumps[:, 0] - sin * bumps[:, 1]
    missing_y = sin * bumps[:, 0] + cos * bumps[:, 1]
    odometry = np.empty_like(true_poses)
    odometry[0] = true_poses[0]
    odometry[1:, 0] = true_poses[0, 0] + np.cumsum(trans * np.cos(travel) - missing_x)
    odometry[1:, 1] = true_poses[0, 1] + np.cumsum(trans * np.sin(travel) - missing_y)
    odometry[1:, 2] = normalize_angle(heading_before + rot1 + rot2)
    return odometry


def _episode_starts(total: float, rate: float, rng: np.random.Generator) -> np.ndarray:
    """Metres along the path where episodes of a Poisson process of ``rate`` per metre begin."""
    if rate == 0.0 or total == 0.0:
        return np.empty(0)
    return np.sort(rng.uniform(0.0, total, rng.poisson(rate * total)))


def _slip_steps(
    travelled: np.ndarray, errors: OdometryErrors, rng: np.random.Generator
) -> np.ndarray:
    """(T - 1,) bool: the steps that start inside a slip episode (``travelled`` is the (T,)
    distance driven up to each pose)."""
    starts = _episode_starts(travelled[-1], errors.slip_rate, rng)
    step_start = travelled[:-1]
    inside = (step_start[:, None] >= starts[None, :]) & (
        step_start[:, None] < starts[None, :] + errors.slip_length
    )
    return inside.any(axis=1)


def _bumps(travelled: np.ndarray, errors: OdometryErrors, rng: np.random.Generator) -> np.ndarray:
    """(T - 1, 3) jolt ``dx, dy, dtheta`` (robot frame) of each step: zero but at the bumps."""
    jolts = np.zeros((len(travelled) - 1, 3))
    starts = _episode_starts(travelled[-1], errors.bump_rate, rng)
    if len(starts) == 0:
        return jolts
    steps = np.clip(np.searchsorted(travelled, starts, side="right") - 1, 0, len(jolts) - 1)
    direction = rng.uniform(-np.pi, np.pi, len(starts))
    turn = errors.bump_rotation * rng.choice([-1.0, 1.0], len(starts))
    np.add.at(jolts[:, 0], steps, errors.bump_translation * np.cos(direction))
    np.add.at(jolts[:, 1], steps, errors.bump_translation * np.sin(direction))
    np.add.at(jolts[:, 2], steps, turn)
    return jolts
