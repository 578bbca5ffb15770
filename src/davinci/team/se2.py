"""Planar rigid transforms on (x, y, theta) rows: composition, inverse, relative pose."""

from __future__ import annotations

import numpy as np

from davinci.eval.poses import relative_poses, wrap_angle


def compose(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """``first (+) second`` row by row (broadcasting (3,) against (N, 3)): ``second`` given in
    ``first``'s frame, the result in ``first``'s parent frame."""
    first, second = np.asarray(first, dtype=np.float64), np.asarray(second, dtype=np.float64)
    cos, sin = np.cos(first[..., 2]), np.sin(first[..., 2])
    return np.stack(
        [
            first[..., 0] + cos * second[..., 0] - sin * second[..., 1],
            first[..., 1] + sin * second[..., 0] + cos * second[..., 1],
            wrap_angle(first[..., 2] + second[..., 2]),
        ],
        axis=-1,
    )


def inverse(pose: np.ndarray) -> np.ndarray:
    """``pose^-1``: the parent frame seen from ``pose``."""
    return relative(pose, np.zeros(3))


def relative(origin: np.ndarray, target: np.ndarray) -> np.ndarray:
    """``origin^-1 (+) target`` (broadcasting like :func:`compose`)."""
    origin, target = np.broadcast_arrays(
        np.asarray(origin, dtype=np.float64), np.asarray(target, dtype=np.float64)
    )
    shape = origin.shape
    return relative_poses(origin.reshape(-1, 3), target.reshape(-1, 3)).reshape(shape)


def transform_points(pose: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(N, 2) points given in ``pose``'s frame, in its parent frame."""
    cos, sin = np.cos(pose[2]), np.sin(pose[2])
    rotation = np.array([[cos, -sin], [sin, cos]])
    return np.asarray(points, dtype=np.float64) @ rotation.T + pose[:2]


def path_change(before: np.ndarray, after: np.ndarray) -> tuple[dict[str, float], float]:
    """How far ``after`` (N, 3) moved each pose of ``before``: ({"mean", "max"} metres, the
    largest turn in degrees)."""
    shift = np.hypot(*(after[:, :2] - before[:, :2]).T)
    turn = np.abs(wrap_angle(after[:, 2] - before[:, 2])).max()
    return {"mean": float(shift.mean()), "max": float(shift.max())}, float(np.degrees(turn))
