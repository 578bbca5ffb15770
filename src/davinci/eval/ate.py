"""Absolute trajectory error (ATE): RMSE of positions after the best rigid 2-D alignment.

A SLAM trajectory lives in its own frame (where the robot started), so it is first moved onto the
reference by the rotation and translation that minimise the summed squared position error, the
closed form of Horn (1987) / Umeyama (1991) without scale, then scored by the root mean square of
the remaining position errors. :func:`similarity_scale` is the scale of the same fit with scale
(Umeyama 1991): how much too small (> 1) or too large (< 1) the trajectory came out as a whole.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from davinci.eval.poses import DEFAULT_STAMP_TOLERANCE, match_stamps, validate_trajectory


@dataclass(frozen=True)
class AteScore:
    """ATE of one trajectory against a reference, with the alignment that produced it."""

    rmse: float
    """Root mean square position error after alignment, metres."""
    count: int
    """Trajectory poses matched to a reference pose and scored."""
    skipped: int
    """Trajectory poses with no reference pose within the tolerance."""
    alignment: tuple[float, float, float]
    """(x, y, theta) rigid transform taking trajectory positions onto the reference:
    ``reference ~ R(theta) @ position + (x, y)``."""

    def as_dict(self) -> dict[str, object]:
        return {
            "rmse": self.rmse,
            "count": self.count,
            "skipped": self.skipped,
            "alignment": {
                "x": self.alignment[0],
                "y": self.alignment[1],
                "theta": self.alignment[2],
            },
        }


def align_rigid_2d(points: np.ndarray, targets: np.ndarray) -> tuple[float, float, float]:
    """(x, y, theta) minimising ``sum |R(theta) p_i + (x, y) - q_i|^2`` over (K, 2) point pairs.

    In 2-D the optimal rotation of the centred point sets has the closed form
    ``theta = atan2(sum(p_x q_y - p_y q_x), sum(p_x q_x + p_y q_y))``, the planar case of the SVD
    solution; the translation then maps the rotated centroid onto the target centroid.
    """
    points = np.asarray(points, dtype=np.float64)
    targets = np.asarray(targets, dtype=np.float64)
    point_mean, target_mean = points.mean(axis=0), targets.mean(axis=0)
    p, q = points - point_mean, targets - target_mean
    theta = float(np.arctan2(np.sum(p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0]), np.sum(p * q)))
    cos, sin = np.cos(theta), np.sin(theta)
    x = target_mean[0] - (cos * point_mean[0] - sin * point_mean[1])
    y = target_mean[1] - (sin * point_mean[0] + cos * point_mean[1])
    return float(x), float(y), theta


def ate_rmse(
    trajectory: np.ndarray, reference: np.ndarray, *, tolerance: float = DEFAULT_STAMP_TOLERANCE
) -> AteScore:
    """ATE of an (N, 4) ``timestamp x y theta`` trajectory against an (M, 4) reference.

    Each trajectory pose is paired with the reference pose of nearest stamp if that is at most
    ``tolerance`` seconds away; unpaired poses are counted in ``skipped``. Headings are not scored.
    Raises ValueError with fewer than two pairs, since one pair does not fix a rotation.
    """
    points, targets = _paired_positions(trajectory, reference, tolerance)
    count = len(points)
    x, y, theta = align_rigid_2d(points, targets)
    cos, sin = np.cos(theta), np.sin(theta)
    aligned = points @ np.array([[cos, sin], [-sin, cos]]) + (x, y)
    rmse = float(np.sqrt(np.mean(np.sum((aligned - targets) ** 2, axis=1))))
    return AteScore(
        rmse=rmse, count=count, skipped=len(trajectory) - count, alignment=(x, y, theta)
    )


def similarity_scale(
    trajectory: np.ndarray, reference: np.ndarray, *, tolerance: float = DEFAULT_STAMP_TOLERANCE
) -> float:
    """The scale s of the similarity transform ``reference ~ s R(theta) p + t`` that best lays the
    (N, 4) ``trajectory``'s positions onto the reference's (paired as in :func:`ate_rmse`).

    s > 1: the trajectory (and the map drawn along it) came out too small. In 2-D Umeyama's
    (1991) solution is ``s = hypot(sum p . q, sum p x q) / sum |p|^2`` for the centred positions
    p and their partners q (the rotation is that of :func:`align_rigid_2d`).
    """
    points, targets = _paired_positions(trajectory, reference, tolerance)
    p, q = points - points.mean(axis=0), targets - targets.mean(axis=0)
    cross = np.sum(p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0])
    return float(np.hypot(np.sum(p * q), cross) / np.sum(p * p))


def _paired_positions(
    trajectory: np.ndarray, reference: np.ndarray, tolerance: float
) -> tuple[np.ndarray, np.ndarray]:
    """(K, 2) trajectory positions and their reference partners (nearest stamp within
    ``tolerance``); ValueError with fewer than two pairs, since one pair does not fix a rotation."""
    trajectory = validate_trajectory(trajectory)
    reference = validate_trajectory(reference, "reference")
    partner = match_stamps(trajectory[:, 0], reference[:, 0], tolerance)
    paired = partner >= 0
    count = int(paired.sum())
    if count < 2:
        raise ValueError(
            f"only {count} of {len(trajectory)} trajectory poses have a reference pose within "
            f"{tolerance} s; the alignment needs at least 2"
        )
    return trajectory[paired, 1:3], reference[partner[paired], 1:3]
