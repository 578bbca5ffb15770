"""Online calibration of the systematic odometry error from the scan-matched motion.

Wheel odometry reports the distance driven off by a constant factor (a worn or mis-measured
wheel), turns off by another (the wheel base) and lets the heading creep in proportion to the
distance (unequal wheels). In a featureless corridor the scan matcher cannot see motion along
the corridor, so the particles follow the odometry there and a 1 % scale error becomes a map 1 %
too short. Where the matcher does see (rooms, corners, turns), its motion is the truth; this
module regresses it on the odometry's and corrects every later odometry increment before the
motion model samples it (Probabilistic Robotics Table 5.6 takes the corrected deltas).

The model, per step, with odometry deltas (rot1, trans, rot2) and the matched translation along
the direction of travel ``m_trans`` and rotation ``m_rot``:

    m_trans = s * trans                          + e_trans
    m_rot   = r * (rot1 + rot2) + d * trans      + e_rot

``s`` the distance scale, ``r`` the turn scale, ``d`` the heading drift in rad per metre. What
the matcher says of a step, and how surely, is read off the particles (:func:`matched_evidence`):
a step it saw well counts fully, a step along a featureless corridor not at all, and a turn on
the spot says nothing about ``s``. The estimate is Bayesian linear regression in information
form (recursive least squares) from the prior of a calibrated robot: no random numbers, the
same for any thread count, and a fixed-size state (:meth:`OdometryCalibration.to_array`) that
map task records carry from pass to pass.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from davinci.slam.motion import wrap_angle
from davinci.slam.motion_noise import STATE_SIZE as NOISE_STATE_SIZE
from davinci.slam.motion_noise import MotionNoiseFit

PRIOR_MEAN = np.array([1.0, 1.0, 0.0])
"""Distance scale, turn scale, heading drift (rad/m) of a calibrated robot."""
PRIOR_STD = np.array([0.05, 0.05, 0.02])
"""A few percent on the scales and 1 deg per metre of drift are what mis-sized or worn wheels
give; larger systematic errors are still learnt, only more slowly."""
FOLLOWED = 0.95
"""A matcher whose matched increments follow the motion samples this closely or more (the slope
of one on the other) sees nothing of the increment: that step is no evidence."""
LEAST_FOLLOWED = 0.05
"""The slope counted at least: with 30 particles a slope under it is the sampling noise of a
matcher that saw the increment well, and 1/slope must not blow up."""
GATE_STD = np.array([np.inf, 0.004, 0.001])
"""Posterior standard deviations under which a learnt parameter is applied; before, the robot
counts as calibrated in it. Early in a run a few turns seen in one room put the turn scale at
0.89-0.97 with a wide posterior, and applying it cost more than it gained; the distance scale
is applied at once, since a corridor driven before it settled is a corridor too short
(simulated corridor, seed 0: ATE 0.21 m ungated, 0.42 m gated at 0.01, 0.89 m at 0.004).
"""
LIMIT = np.array([0.1, 0.1, 0.02])
"""Largest correction applied: 10 % on the scales, 1.1 deg per metre of drift."""
STATE_SIZE = 12 + NOISE_STATE_SIZE
"""3x3 information matrix and 3-vector information, flattened, then the motion noise fit's."""


def particle_increments(
    before: np.ndarray, after: np.ndarray, odometry: tuple[float, float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """(translation along the odometry's direction of travel, rotation) of each particle's move
    from its poses ``before`` (K, 3) to ``after`` (K, 3), with ``odometry`` the (rot1, trans,
    rot2) of the step as the motion model applied it (corrected)."""
    heading = before[:, 2] + odometry[0]
    moved = after[:, :2] - before[:, :2]
    along = moved[:, 0] * np.cos(heading) + moved[:, 1] * np.sin(heading)
    turn = wrap_angle(after[:, 2] - before[:, 2])
    return along, turn


@dataclass
class OdometryCalibration:
    """The running estimate of (distance scale, turn scale, heading drift) of one robot."""

    information: np.ndarray
    """(3, 3) inverse covariance of the estimate."""
    information_vector: np.ndarray
    """(3,) information matrix times the estimate."""
    noise: MotionNoiseFit = field(default_factory=MotionNoiseFit.unfitted)
    """The random part of the odometry error, fitted from the same residuals."""

    @classmethod
    def uncalibrated(cls) -> OdometryCalibration:
        """The prior: a calibrated robot, give or take PRIOR_STD."""
        information = np.diag(1.0 / PRIOR_STD**2)
        return cls(information, information @ PRIOR_MEAN)

    @classmethod
    def from_array(cls, state: np.ndarray) -> OdometryCalibration:
        state = np.asarray(state, dtype=np.float64)
        if state.shape != (STATE_SIZE,):
            raise ValueError(f"odometry calibration state must have {STATE_SIZE} values")
        noise = MotionNoiseFit.from_array(state[12:])
        return cls(state[:9].reshape(3, 3).copy(), state[9:12].copy(), noise)

    def to_array(self) -> np.ndarray:
        return np.concatenate(
            [self.information.ravel(), self.information_vector, self.noise.to_array()]
        )

    @property
    def estimate(self) -> np.ndarray:
        """(distance scale, turn scale, heading drift in rad/m): the posterior mean."""
        return np.linalg.solve(self.information, self.information_vector)

    @property
    def applied(self) -> np.ndarray:
        """The estimate as :meth:`corrected` applies it: each parameter only once its posterior
        standard deviation is under GATE_STD, and by at most LIMIT."""
        settled = np.sqrt(np.diag(np.linalg.inv(self.information))) <= GATE_STD
        change = np.clip(self.estimate - PRIOR_MEAN, -LIMIT, LIMIT)
        return PRIOR_MEAN + np.where(settled, change, 0.0)

    def corrected(self, odometry: tuple[float, float, float]) -> tuple[float, float, float]:
        """The odometry deltas (rot1, trans, rot2) as the robot really moved, by the estimate:
        the inverse of the systematic error of the model above, the drift split over both
        rotations."""
        rot1, trans, rot2 = odometry
        scale, turn_scale, drift = self.applied
        return (
            turn_scale * rot1 + drift * trans / 2,
            scale * trans,
            turn_scale * rot2 + drift * trans / 2,
        )

    def observe(
        self,
        odometry: tuple[float, float, float],
        sampled: tuple[np.ndarray, np.ndarray],
        matched: tuple[np.ndarray, np.ndarray],
        alphas: tuple[float, float, float, float],
    ) -> None:
        """Fold in one step: its raw ``odometry`` deltas and each particle's (translation,
        rotation) increment as the motion model ``sampled`` it and as the matcher ``matched`` it
        (:func:`particle_increments`); ``alphas`` the configured motion noise (Table 5.6) that
        the noise fit scales."""
        evidence = [matched_evidence(*pair) for pair in zip(sampled, matched, strict=True)]
        means, precisions = (np.array(values) for values in zip(*evidence, strict=True))
        rot1, trans, rot2 = odometry
        rows = np.array([[trans, 0.0, 0.0], [0.0, rot1 + rot2, trans]])
        residuals = means - rows @ self.estimate
        self.noise.observe(odometry, alphas, residuals, precisions)
        variances = self.noise.predicted_variances(odometry, alphas)
        precisions = precisions * outlier_weights(residuals, precisions, variances)
        self.information += rows.T @ (rows * precisions[:, None])
        self.information_vector += rows.T @ (means * precisions)


CAUCHY_WIDTH = 2.385
"""Residuals in units of their standard deviation at which a step counts half (the Cauchy
weight's 95 % efficiency constant)."""


def outlier_weights(
    residuals: np.ndarray, precisions: np.ndarray, variances: np.ndarray
) -> np.ndarray:
    """Cauchy weights of residuals against the current estimate: a wheel slip or a bump is no
    systematic error, and in least squares its 30 % excess in a few steps drags the scale."""
    with np.errstate(divide="ignore"):
        spread = np.where(precisions > 0, 1.0 / precisions, 0.0) + variances
    scaled = residuals**2 / np.maximum(spread, 1e-12)
    return 1.0 / (1.0 + scaled / CAUCHY_WIDTH**2)


def matched_evidence(sampled: np.ndarray, matched: np.ndarray) -> tuple[float, float]:
    """(mean, precision) of what the scan matcher alone says of one increment.

    Each particle's matched increment is the posterior mean of its Gaussian motion sample
    ``sampled`` (the prior, variance v0 over the particles) and the matcher's evidence (mean z,
    precision l): matched = b sampled + (1 - b) z with b = (1/v0) / (1/v0 + l). The slope b of
    matched on sampled over the particles gives l = (1 - b) / (b v0), and the means give z. In a
    featureless corridor the particles stay where they were sampled along it (b = 1): no
    evidence, so the estimate does not confirm itself there; where the matcher sees, it pulls
    every sample to the same place (b near 0).
    """
    spread = sampled - sampled.mean()
    variance = float(spread @ spread) / len(spread)
    if variance == 0.0:
        return float(sampled.mean()), 0.0
    slope = float(spread @ (matched - matched.mean())) / (variance * len(spread))
    if slope >= FOLLOWED:
        return float(sampled.mean()), 0.0
    slope = max(slope, LEAST_FOLLOWED)
    mean = (float(matched.mean()) - slope * float(sampled.mean())) / (1.0 - slope)
    return mean, (1.0 - slope) / (slope * variance)
