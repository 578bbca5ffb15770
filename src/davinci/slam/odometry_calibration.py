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

``s`` the distance scale, ``r`` the turn scale, ``d`` the heading drift in rad per metre. The
errors' variances are the motion model's own (Table 5.6 lines 5-7 with the configured alphas)
plus the matcher's resolution, so a long step counts more than a short one and a turn on the
spot says nothing about ``s``. The estimate is Bayesian linear regression in information form
(recursive least squares), from a prior of a calibrated robot: deterministic, order-free within
a step, and a fixed-size state (:meth:`OdometryCalibration.to_array`) that map task records carry
from pass to pass.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PRIOR_MEAN = np.array([1.0, 1.0, 0.0])
"""Distance scale, turn scale, heading drift (rad/m) of a calibrated robot."""
PRIOR_STD = np.array([0.05, 0.05, 0.02])
"""A few percent on the scales and 1 deg per metre of drift are what mis-sized or worn wheels
give; larger systematic errors are still learnt, only more slowly."""
MATCH_STD = np.array([0.005, 0.005])
"""Metres and radians: the noise of one matched increment (the hill climber's last steps are
1.6 mm and 1.6 mrad; the map's cells 5 cm), which bounds what a short step can tell."""
STATE_SIZE = 12
"""3x3 information matrix and 3-vector information, flattened."""


def matched_increment(
    before: np.ndarray, after: np.ndarray, odometry: tuple[float, float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """(translation along the odometry's direction of travel, rotation) of each particle's move
    from its poses ``before`` (K, 3) to ``after`` (K, 3), with ``odometry`` the (rot1, trans,
    rot2) of the step as the motion model applied it (corrected)."""
    rot1 = odometry[0]
    heading = before[:, 2] + rot1
    along = (after[:, 0] - before[:, 0]) * np.cos(heading) + (after[:, 1] - before[:, 1]) * np.sin(
        heading
    )
    turn = (after[:, 2] - before[:, 2] + np.pi) % (2.0 * np.pi) - np.pi
    return along, turn


@dataclass
class OdometryCalibration:
    """The running estimate of (distance scale, turn scale, heading drift) of one robot."""

    information: np.ndarray
    """(3, 3) inverse covariance of the estimate."""
    information_vector: np.ndarray
    """(3,) information matrix times the estimate."""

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
        return cls(state[:9].reshape(3, 3).copy(), state[9:].copy())

    def to_array(self) -> np.ndarray:
        return np.concatenate([self.information.ravel(), self.information_vector])

    @property
    def estimate(self) -> np.ndarray:
        """(distance scale, turn scale, heading drift in rad/m): the posterior mean."""
        return np.linalg.solve(self.information, self.information_vector)

    def corrected(
        self, odometry: tuple[float, float, float]
    ) -> tuple[float, float, float]:
        """The odometry deltas (rot1, trans, rot2) as the robot really moved, by the estimate:
        the inverse of the systematic error of the model above, the drift split over both
        rotations."""
        rot1, trans, rot2 = odometry
        scale, turn_scale, drift = self.estimate
        return (
            turn_scale * rot1 + drift * trans / 2,
            scale * trans,
            turn_scale * rot2 + drift * trans / 2,
        )

    def observe(
        self,
        odometry: tuple[float, float, float],
        matched_trans: float,
        matched_rot: float,
        alphas: tuple[float, float, float, float],
    ) -> None:
        """Fold in one step: raw odometry deltas and the matched (weighted mean) motion.

        The variances are Table 5.6's for the step plus the matcher's (MATCH_STD)."""
        rot1, trans, rot2 = odometry
        a1, a2, a3, a4 = alphas
        turns = rot1**2 + rot2**2
        trans_variance = a3 * trans**2 + a4 * turns + MATCH_STD[0] ** 2
        rot_variance = a1 * turns + 2 * a2 * trans**2 + MATCH_STD[1] ** 2
        rows = np.array([[trans, 0.0, 0.0], [0.0, rot1 + rot2, trans]])
        targets = np.array([matched_trans, matched_rot])
        precision = 1.0 / np.array([trans_variance, rot_variance])
        self.information += rows.T @ (rows * precision[:, None])
        self.information_vector += rows.T @ (targets * precision)
