"""The odometry motion model's noise (alpha1..alpha4 of Probabilistic Robotics Table 5.6) fitted
online from the residuals between the scan-matched and the calibrated odometry increments.

Per step, with the odometry deltas (rot1, trans, rot2) and the residuals of the matched
translation ``e_t`` and rotation ``e_w`` once the systematic error is taken out
(davinci.slam.odometry_calibration), Table 5.6's noise summed over the step's deltas gives

    E[e_t^2] = alpha3 * trans^2 + alpha4 * (rot1^2 + rot2^2)          + 1 / l_t
    E[e_w^2] = alpha1 * (rot1^2 + rot2^2) + 2 * alpha2 * trans^2      + 1 / l_w

with ``l`` the precision of what the matcher saw (``matched_evidence``). Each channel is a
linear regression of the squared residual on its two regressors in information form, each step
weighted by the inverse square of its predicted variance (the variance of a squared Gaussian
residual is twice its variance squared) and its squared residual cut at CLIP times the
prediction, so that a wheel slip or a bump, a fault and no noise, moves it by a bounded amount.
The fit is of factors on the configured alphas, prior 1 worth PRIOR_STEPS steps, kept within a
factor BOUND of 1. Deterministic, a fixed-size state (:meth:`MotionNoiseFit.to_array`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PRIOR_STEPS = 100.0
"""Steps of evidence the configured alphas are worth: a few rooms' driving before the fit moves."""
CLIP = 9.0
"""A squared residual counts at most this many times its predicted variance (3 sigma)."""
BOUND = 4.0
"""The fitted alphas stay within this factor of the configured ones (a twice too wide spread
already costs accuracy, docs/slam.md)."""
STATE_SIZE = 12
"""Two channels' 2x2 information matrix and 2-vector."""


def regressors(
    odometry: tuple[float, float, float], alphas: tuple[float, float, float, float]
) -> np.ndarray:
    """(2, 2): the translation channel's (alpha3 trans^2, alpha4 turns) and the rotation
    channel's (alpha1 turns, 2 alpha2 trans^2), the coefficients of the factors the fit scales
    the configured ``alphas`` by."""
    rot1, trans, rot2 = odometry
    a1, a2, a3, a4 = alphas
    turns = rot1**2 + rot2**2
    return np.array([[a3 * trans**2, a4 * turns], [a1 * turns, 2.0 * a2 * trans**2]])


@dataclass
class MotionNoiseFit:
    """Running estimate of the factors (alpha1..alpha4 over the configured ones)."""

    information: np.ndarray
    """(2, 2, 2): per channel (translation, rotation) the information matrix of its factors
    (alpha3, alpha4) and (alpha1, alpha2)."""
    information_vector: np.ndarray
    """(2, 2): per channel the information vector."""

    @classmethod
    def unfitted(cls) -> MotionNoiseFit:
        """The prior: the configured alphas (factors 1), worth PRIOR_STEPS steps."""
        information = np.tile(np.eye(2) * PRIOR_STEPS, (2, 1, 1))
        return cls(information, information.sum(axis=2))

    @classmethod
    def from_array(cls, state: np.ndarray) -> MotionNoiseFit:
        state = np.asarray(state, dtype=np.float64)
        if state.shape != (STATE_SIZE,):
            raise ValueError(f"motion noise state must have {STATE_SIZE} values")
        return cls(state[:8].reshape(2, 2, 2).copy(), state[8:].reshape(2, 2).copy())

    def to_array(self) -> np.ndarray:
        return np.concatenate([self.information.ravel(), self.information_vector.ravel()])

    @property
    def factors(self) -> np.ndarray:
        """(4,) fitted over configured alpha1..alpha4, the posterior mean within BOUND of 1."""
        trans, rot = (
            np.linalg.solve(self.information[c], self.information_vector[c]) for c in (0, 1)
        )
        return np.clip(np.concatenate([rot, trans]), 1.0 / BOUND, BOUND)

    def alphas(self, configured: tuple[float, float, float, float]) -> tuple[float, ...]:
        """The fitted alpha1..alpha4 for a run ``configured`` with these."""
        return tuple(float(v) for v in np.asarray(configured) * self.factors)

    def predicted_variances(
        self, odometry: tuple[float, float, float], configured: tuple[float, float, float, float]
    ) -> np.ndarray:
        """(translation, rotation) variances of one step's random motion error by the fit."""
        a1, a2, a3, a4 = self.factors
        rows = regressors(odometry, configured)
        return np.einsum("cj,cj->c", rows, np.array([[a3, a4], [a1, a2]]))

    def observe(
        self,
        odometry: tuple[float, float, float],
        configured: tuple[float, float, float, float],
        residuals: np.ndarray,
        precisions: np.ndarray,
    ) -> None:
        """Fold in one step's (translation, rotation) ``residuals`` of the matched increment
        against the calibrated odometry, with the matcher's ``precisions`` (0: it saw nothing of
        that channel, which then says nothing of the noise either)."""
        rows = regressors(odometry, configured)
        noise = self.predicted_variances(odometry, configured)
        for channel in (0, 1):
            if precisions[channel] <= 0 or noise[channel] <= 0:
                continue
            seen = 1.0 / precisions[channel]
            spread = noise[channel] + seen
            squared = min(residuals[channel] ** 2, CLIP * spread) - seen
            x = rows[channel] / spread
            self.information[channel] += np.outer(x, x)
            self.information_vector[channel] += x * squared / spread
