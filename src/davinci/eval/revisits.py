"""Revisit consistency: how closely a path's scans agree where the robot came back.

It needs no ground truth. Every scan's returns are laid into the world along the path, and each
sampled return is scored by its distance to the nearest return of a scan from another part of
the run (at least one tenth of its duration away). A path that closes its loops right puts a
wall in the same place on every visit, so the distances stay at the range noise; a loop closed
wrong, a map too small or too large, or a bent corridor make them grow. On the simulated suite
cases the exact truths score better than every estimate (docs/slam.md, "What the semi-real
truths can measure"), which is what makes the score a check on a reference path as well.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from davinci.eval.poses import DEFAULT_STAMP_TOLERANCE, match_stamps, validate_trajectory
from davinci.io.stream import Scan
from davinci.registration.correlative import scan_points

RANGE_CAP = 20.0
"""Metres: returns beyond it are left out (their range noise would dominate the distances)."""
CHUNKS = 10
"""The run is cut into this many equal spans of time; a return is compared only with returns of
spans at least one span away, i.e. from scans taken at least a tenth of the run apart."""
REACH = 0.5
"""Metres: a return with no other visit's return this close saw a place seen only once."""


@dataclass(frozen=True)
class RevisitScore:
    median: float
    """Metres: median distance of a sampled return to the nearest return of another visit."""
    p90: float
    """Metres: its 90th percentile (the doubled walls of a loop closed wrong show here first)."""
    count: int
    """Sampled returns that had another visit's return within REACH."""


def world_returns(
    scans: Sequence[Scan],
    trajectory: np.ndarray,
    laser_offset: np.ndarray,
    max_range: float,
    *,
    tolerance: float = DEFAULT_STAMP_TOLERANCE,
) -> tuple[np.ndarray, np.ndarray]:
    """((K, 2) world positions, (K,) stamps) of the returns of every scan with a pose of the
    (N, 4) ``timestamp x y theta`` trajectory within ``tolerance`` seconds of its stamp."""
    trajectory = validate_trajectory(trajectory)
    partner = match_stamps(np.array([scan.stamp for scan in scans]), trajectory[:, 0], tolerance)
    points, stamps = [], []
    for scan, index in zip(scans, partner, strict=True):
        if index < 0:
            continue
        x, y, theta = trajectory[index, 1:4]
        cos, sin = np.cos(theta), np.sin(theta)
        local = scan_points(scan.ranges, scan.angles, max_range, laser_offset, RANGE_CAP)
        points.append(local @ np.array([[cos, sin], [-sin, cos]]) + (x, y))
        stamps.append(np.full(len(local), scan.stamp))
    if not points:
        raise ValueError(f"no scan has a trajectory pose within {tolerance} s of its stamp")
    return np.concatenate(points), np.concatenate(stamps)


def revisit_distances(
    points: np.ndarray, stamps: np.ndarray, *, samples: int = 20000, seed: int = 0
) -> np.ndarray:
    """Distances (m) from up to ``samples`` of the (K, 2) returns, drawn with ``seed``, to the
    nearest return at least one of CHUNKS spans of the run away in time; returns with none
    within REACH are left out."""
    span = float(stamps.max() - stamps.min())
    chunk = np.minimum(((stamps - stamps.min()) / (span or 1.0) * CHUNKS).astype(int), CHUNKS - 1)
    rng = np.random.default_rng(seed)
    picked = rng.choice(len(points), size=min(samples, len(points)), replace=False)
    nearest = np.full(len(picked), np.inf)
    for own in range(CHUNKS):
        mine = picked[chunk[picked] == own]
        others = np.abs(chunk - own) >= 2
        if len(mine) == 0 or not others.any():
            continue
        distances, _ = cKDTree(points[others]).query(points[mine], distance_upper_bound=REACH)
        nearest[chunk[picked] == own] = distances
    return nearest[np.isfinite(nearest)]


def revisit_score(
    scans: Sequence[Scan],
    trajectory: np.ndarray,
    laser_offset: np.ndarray,
    max_range: float,
    *,
    seed: int = 0,
    tolerance: float = DEFAULT_STAMP_TOLERANCE,
) -> RevisitScore:
    """The revisit consistency of ``trajectory`` over ``scans`` (paired by stamp within
    ``tolerance`` seconds); ValueError if the run never comes back to a place it saw a tenth of
    the run earlier."""
    returns = world_returns(scans, trajectory, laser_offset, max_range, tolerance=tolerance)
    distances = revisit_distances(*returns, seed=seed)
    if len(distances) == 0:
        raise ValueError(
            f"no return has one from another part of the run within {REACH} m: the run never "
            "comes back to a place it saw, so revisit consistency says nothing about it"
        )
    return RevisitScore(
        float(np.median(distances)), float(np.percentile(distances, 90)), len(distances)
    )
