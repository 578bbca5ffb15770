"""The simulated laser: exact ranges corrupted as a real range finder corrupts them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BeamNoise:
    """The four-part beam model of Probabilistic Robotics, Section 6.3 (eqs. 6.4-6.10, Table 6.1).

    Each reading is, with these probabilities, a short reading from an unmodelled obstacle
    (``p_short``, exponential with rate ``short_rate`` 1/m and cut at the true range), a sensor
    failure reported as maximum range (``p_max``), or a uniform random reading (``p_rand``);
    otherwise the true range plus Gaussian noise of ``sigma + sigma_per_metre * range`` metres
    (a time-of-flight sensor's error grows with the distance). Beams that hit no wall within
    the maximum range read the maximum range.

    Clutter (0 by default): ``clutter_objects`` unmodelled obstacles per scan on average (people,
    chairs, boxes; a Poisson count, new ones every scan), each ``clutter_size`` metres wide at a
    distance uniform up to ``clutter_range``, cut short every beam that meets them before a wall:
    unlike ``p_short``, which cuts single beams, an obstacle cuts a run of neighbouring beams at one
    range, as a real one does.
    """

    sigma: float = 0.01
    p_short: float = 0.005
    short_rate: float = 1.0
    p_max: float = 0.002
    p_rand: float = 0.0005
    sigma_per_metre: float = 0.0
    clutter_objects: float = 0.0
    clutter_size: float = 0.4
    clutter_range: float = 6.0

    def __post_init__(self) -> None:
        if self.sigma < 0 or self.short_rate <= 0 or self.sigma_per_metre < 0:
            raise ValueError(
                f"beam noise: sigma and sigma_per_metre must be >= 0 and short_rate > 0, got {self}"
            )
        if self.clutter_objects < 0 or self.clutter_size <= 0 or self.clutter_range <= 0:
            raise ValueError(
                "beam noise: clutter_objects must be >= 0, clutter_size and clutter_range > 0, "
                f"got {self}"
            )
        total = self.p_short + self.p_max + self.p_rand
        if min(self.p_short, self.p_max, self.p_rand) < 0 or total > 1:
            raise ValueError(f"beam noise: probabilities must be >= 0 and sum to <= 1, got {self}")


def sample_beam_model(
    true_ranges: np.ndarray,
    max_range: float,
    noise: BeamNoise,
    rng: np.random.Generator,
    angles: np.ndarray | None = None,
) -> np.ndarray:
    """Readings for exact ``true_ranges`` (``inf`` for no hit), sampled from the beam model.

    Every reading lies in ``[0, max_range]``; ``max_range`` means "no return". ``true_ranges`` is
    (n,) for one scan or (S, n) for S scans; clutter needs the beam ``angles`` (n,) of the scan
    (radians; required when ``noise.clutter_objects > 0``).
    """
    shape = true_ranges.shape
    no_hit = ~np.isfinite(true_ranges)
    hit_ranges = np.where(no_hit, max_range, true_ranges)
    # Draw every part for every beam so that the random stream does not depend on the walls.
    sigma = noise.sigma + noise.sigma_per_metre * hit_ranges
    gaussian = hit_ranges + sigma * rng.standard_normal(shape)
    choice = rng.random(shape)
    # Inverse CDF of the exponential cut at the true range (eq. 6.7).
    short = -np.log1p(-rng.random(shape) * -np.expm1(-noise.short_rate * hit_ranges))
    short /= noise.short_rate
    uniform = rng.random(shape) * max_range
    thresholds = np.cumsum([noise.p_short, noise.p_max, noise.p_rand])
    readings = np.select(
        # A beam with no wall ahead cannot come back short; it falls through to "no return".
        [
            (choice < thresholds[0]) & ~no_hit,
            choice < thresholds[1],
            choice < thresholds[2],
            no_hit,
        ],
        [short, max_range, uniform, max_range],
        default=gaussian,
    )
    if noise.clutter_objects > 0:
        if angles is None:
            raise ValueError("beam noise with clutter needs the beam angles")
        clutter = clutter_ranges(shape, np.asarray(angles, dtype=np.float64), noise, rng)
        # The clutter's own range gets the same noise as a wall's at that distance.
        sigma = noise.sigma + noise.sigma_per_metre * np.where(np.isfinite(clutter), clutter, 0)
        blocked = clutter < np.where(no_hit, np.inf, readings)
        clutter_reading = clutter + sigma * rng.standard_normal(shape)
        readings = np.where(blocked, clutter_reading, readings)
    return np.clip(readings, 0.0, max_range)


def clutter_ranges(
    shape: tuple[int, ...], angles: np.ndarray, noise: BeamNoise, rng: np.random.Generator
) -> np.ndarray:
    """``shape`` (S, n) or (n,): distance to the nearest clutter obstacle along each beam (``inf``
    where none is in the way).

    An obstacle of width ``w`` at distance ``d`` in direction ``phi`` covers the beams within
    ``atan(w / 2d)`` of ``phi``; its direction is uniform over the scan's field of view.
    """
    scans = shape[0] if len(shape) == 2 else 1
    ranges = np.full((scans, len(angles)), np.inf)
    counts = rng.poisson(noise.clutter_objects, scans)
    owner = np.repeat(np.arange(scans), counts)
    distance = rng.uniform(0.3, noise.clutter_range, len(owner))
    direction = rng.uniform(angles.min(), angles.max(), len(owner))
    half_width = np.arctan(noise.clutter_size / 2 / distance)
    for scan, d, phi, half in zip(owner, distance, direction, half_width, strict=True):
        covered = np.abs(angles - phi) <= half
        ranges[scan, covered] = np.minimum(ranges[scan, covered], d)
    return ranges.reshape(shape)
