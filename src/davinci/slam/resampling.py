"""Particle weights: normalisation, effective sample size, low-variance resampling."""

from __future__ import annotations

import numpy as np


def normalized_weights(log_weights: np.ndarray, gain: float = 1.0) -> np.ndarray:
    """w_i proportional to exp(gain * log_w_i), summing to 1 (computed stably from the maximum).

    ``gain`` < 1 flattens the weights, as GMapping's 1 / (ogain * N) does against overconfident
    beam-independence assumptions in the likelihood.
    """
    shifted = np.exp(gain * (log_weights - np.max(log_weights)))
    return shifted / shifted.sum()


def effective_sample_size(weights: np.ndarray) -> float:
    """N_eff = 1 / sum w_i^2 of normalised weights (Probabilistic Robotics Sec. 4.3.4)."""
    return float(1.0 / np.sum(np.square(weights)))


def low_variance_resample(
    weights: np.ndarray, rng: np.random.Generator, count: int | None = None
) -> np.ndarray:
    """Indices of the survivors, ascending (Probabilistic Robotics Table 4.4, low_variance_sampler).

    One random offset r in [0, 1/M) and M equally spaced pointers r + m/M through the cumulative
    weights: every particle with weight w survives floor(w M) or ceil(w M) times.
    """
    count = len(weights) if count is None else count
    pointers = (rng.random() + np.arange(count)) / count
    cumulative = np.cumsum(weights)
    cumulative[-1] = 1.0  # guard against rounding leaving the last pointer past the end
    return np.searchsorted(cumulative, pointers, side="left")


def copy_plan(indices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(sources, targets) so that ``x[targets] = x[sources]`` turns x into x[indices], reordered.

    A survivor keeps its own slot; the extra copies of multiply drawn particles go to the slots of
    the particles that died. This lets resampling touch only the particles that change.
    """
    count = len(indices)
    survivors, copies = np.unique(indices, return_counts=True)
    dead = np.setdiff1d(np.arange(count), survivors)
    sources = np.repeat(survivors, copies - 1)
    return sources, dead
