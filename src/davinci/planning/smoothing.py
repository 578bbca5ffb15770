"""Smoothing a grid path by line-of-sight shortcuts that never enter a blocked (inflated) cell.

Greedy string pulling (as in Theta*'s post-processing): from each kept waypoint, the path jumps to
the farthest later waypoint it can see. "Sees" is an exact grid traversal of the segment
(Amanatides & Woo 1987): every cell the segment touches must be free, and where it passes exactly
through a cell corner both side cells must be free, so no shortcut clips an obstacle's corner.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def segment_is_clear(blocked, x0: float, y0: float, x1: float, y1: float) -> bool:
    """Whether the segment between continuous grid points (col, row) touches only free cells."""
    height, width = blocked.shape
    col, row = math.floor(x0), math.floor(y0)
    end_col, end_row = math.floor(x1), math.floor(y1)
    dx, dy = x1 - x0, y1 - y0
    step_col = 1 if dx > 0 else -1
    step_row = 1 if dy > 0 else -1
    t_max_x = ((col + (1 if dx > 0 else 0)) - x0) / dx if dx != 0 else np.inf
    t_max_y = ((row + (1 if dy > 0 else 0)) - y0) / dy if dy != 0 else np.inf
    t_delta_x = abs(1.0 / dx) if dx != 0 else np.inf
    t_delta_y = abs(1.0 / dy) if dy != 0 else np.inf
    for _ in range(abs(end_col - col) + abs(end_row - row) + 2):
        if row < 0 or row >= height or col < 0 or col >= width or blocked[row, col]:
            return False
        if col == end_col and row == end_row:
            return True
        if abs(t_max_x - t_max_y) < 1e-9:  # through a corner: both side cells count
            side_col, side_row = col + step_col, row + step_row
            if side_col < 0 or side_col >= width or side_row < 0 or side_row >= height:
                return False
            if blocked[row, side_col] or blocked[side_row, col]:
                return False
            col, row = side_col, side_row
            t_max_x += t_delta_x
            t_max_y += t_delta_y
        elif t_max_x < t_max_y:
            col += step_col
            t_max_x += t_delta_x
        else:
            row += step_row
            t_max_y += t_delta_y
    return False


@njit(cache=True, nogil=True)
def _shortcut(blocked, points):
    keep = np.zeros(points.shape[0], dtype=np.bool_)
    keep[0] = True
    anchor = 0
    while anchor < points.shape[0] - 1:
        farthest = anchor + 1
        for candidate in range(points.shape[0] - 1, anchor + 1, -1):
            if segment_is_clear(
                blocked,
                points[anchor, 0],
                points[anchor, 1],
                points[candidate, 0],
                points[candidate, 1],
            ):
                farthest = candidate
                break
        keep[farthest] = True
        anchor = farthest
    return keep


def shortcut(blocked: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The waypoints of ``points`` ((N, 2) continuous (col, row), consecutive ones mutually
    visible) that greedy line-of-sight shortcutting keeps, first and last included."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    if len(points) <= 2:
        return points
    return points[_shortcut(blocked, points)]


def densify(points: np.ndarray, spacing: float) -> np.ndarray:
    """The polyline ``points`` (N, 2) resampled so consecutive points are at most ``spacing``
    apart (its vertices kept): nav_msgs/Path consumers expect about one pose per cell."""
    points = np.asarray(points, dtype=np.float64)
    if len(points) < 2:
        return points
    pieces = [points[:1]]
    for start, end in itertools.pairwise(points):
        steps = max(1, math.ceil(float(np.hypot(*(end - start))) / spacing))
        fractions = np.arange(1, steps + 1)[:, None] / steps
        pieces.append(start + fractions * (end - start))
    return np.concatenate(pieces)


def polyline_length(points: np.ndarray) -> float:
    points = np.asarray(points, dtype=np.float64)
    return float(np.hypot(*np.diff(points, axis=0).T).sum()) if len(points) > 1 else 0.0
