"""The odometry motion model, sampled for a whole particle set at once."""

from __future__ import annotations

import numpy as np


def wrap_angle(angle: np.ndarray | float) -> np.ndarray | float:
    """Angles wrapped into [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2.0 * np.pi) - np.pi


MIN_TRAVEL = 0.002
"""Metres: a shorter step has no direction of travel worth the name (odometry ticks are mm)."""


def odometry_deltas(previous: np.ndarray, current: np.ndarray) -> tuple[float, float, float]:
    """(delta_rot1, delta_trans, delta_rot2) between two odometry poses (Table 5.6, lines 2-4).

    A step whose heading points backwards is read as reverse driving (negative translation) so that
    backing up does not turn into two half turns with huge rotational noise. A step shorter than
    MIN_TRAVEL is a turn on the spot: all rotation goes to delta_rot2, since atan2 of a millimetre
    step is an arbitrary rot1 (up to 1.4 rad on Intel) that would double the sampled noise.
    """
    dx, dy = current[0] - previous[0], current[1] - previous[1]
    trans = float(np.hypot(dx, dy))
    rot1 = float(wrap_angle(np.arctan2(dy, dx) - previous[2])) if trans >= MIN_TRAVEL else 0.0
    if abs(rot1) > np.pi / 2:
        rot1 = float(wrap_angle(rot1 - np.pi))
        trans = -trans
    rot2 = float(wrap_angle(current[2] - previous[2] - rot1))
    return rot1, trans, rot2


def motion_variances(
    deltas: tuple[float, float, float], alphas: tuple[float, float, float, float]
) -> tuple[float, float, float]:
    """Variances of delta_rot1, delta_trans and delta_rot2 (Probabilistic Robotics Table 5.6,
    lines 5-7: what sample(b^2) is given)."""
    rot1, trans, rot2 = deltas
    a1, a2, a3, a4 = alphas
    return (
        a1 * rot1**2 + a2 * trans**2,
        a3 * trans**2 + a4 * (rot1**2 + rot2**2),
        a1 * rot2**2 + a2 * trans**2,
    )


PRIOR_FLOOR_XY = 0.01
PRIOR_FLOOR_THETA = 0.01
"""Metres and radians added (in quadrature) to the motion prior's spread: a robot standing still
has no motion noise, but its scan may still correct its pose by a few millimetres."""


def motion_prior_weights(
    deltas: tuple[float, float, float], alphas: tuple[float, float, float, float], gain: float
) -> np.ndarray:
    """(w_xy, w_theta): the scan matcher's penalty w_xy |dxy|^2 + w_theta dtheta^2 for moving a
    particle from its motion sample, ``gain`` times the Gaussian motion prior's negative log
    density, its variances Table 5.6's (isotropic in x and y: the translation's variance)."""
    rot1_variance, trans_variance, rot2_variance = motion_variances(deltas, alphas)
    xy = trans_variance + PRIOR_FLOOR_XY**2
    theta = rot1_variance + rot2_variance + PRIOR_FLOOR_THETA**2
    return np.array([gain / (2.0 * xy), gain / (2.0 * theta)])


def sample_motion_model_odometry(
    deltas: tuple[float, float, float],
    poses: np.ndarray,
    alphas: tuple[float, float, float, float],
    rng: np.random.Generator,
) -> np.ndarray:
    """Sample x_t ~ p(x_t | u_t, x_{t-1}) for every particle (Probabilistic Robotics Table 5.6).

    ``u_t`` is given as its ``deltas`` (rot1, trans, rot2) of :func:`odometry_deltas` (lines
    2-4), possibly corrected for the odometry's systematic error
    (davinci.slam.odometry_calibration); ``poses`` is (K, 3). ``alphas`` are the variance
    factors alpha1..alpha4 of the table: sample(b^2) draws from N(0, b^2).
    """
    rot1, trans, rot2 = deltas
    rot1_variance, trans_variance, rot2_variance = motion_variances(deltas, alphas)
    count = len(poses)
    noise = rng.standard_normal((count, 3))
    rot1_hat = rot1 - noise[:, 0] * np.sqrt(rot1_variance)
    trans_hat = trans - noise[:, 1] * np.sqrt(trans_variance)
    rot2_hat = rot2 - noise[:, 2] * np.sqrt(rot2_variance)
    heading = poses[:, 2] + rot1_hat
    moved = np.empty_like(poses)
    moved[:, 0] = poses[:, 0] + trans_hat * np.cos(heading)
    moved[:, 1] = poses[:, 1] + trans_hat * np.sin(heading)
    moved[:, 2] = wrap_angle(heading + rot2_hat)
    return moved
