"""Ray casting on a grid: the cells a laser beam passes through, and where it ends.

Beams are traced cell by cell with Bresenham's line, from the laser's cell to the endpoint's cell,
and stop where they leave the grid (the grid is convex, so a ray that left never comes back).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def beam_returns(ranges, max_range: float, range_cap: float = math.inf):
    """Which beams came back from an obstacle, for one reading (a float) or an array of them.

    A reading at or beyond the laser's ``max_range`` (or NaN) is "no return", and one beyond the
    mapping cap ``range_cap``, the farthest a reading is trusted, says too little of where it
    ends: either still clears space up to the cap (Probabilistic Robotics Table 9.2's inverse
    model, as in GMapping) but marks no obstacle and is no evidence in the measurement models.
    """
    return (ranges < max_range) & (ranges <= range_cap)


@njit(cache=True)
def cell_of(x: float, y: float, origin_x: float, origin_y: float, resolution: float):
    """(column, row) of the cell holding world point (x, y)."""
    return (
        math.floor((x - origin_x) / resolution),
        math.floor((y - origin_y) / resolution),
    )


@njit(cache=True)
def trace_cells(
    start_column: int,
    start_row: int,
    end_column: int,
    end_row: int,
    width: int,
    height: int,
    cells: np.ndarray,
) -> tuple[int, bool]:
    """Write the in-grid cells of the line start -> end into ``cells`` (M, 2) as (column, row).

    Returns (count, reached): ``reached`` tells whether the last written cell is the endpoint's,
    i.e. whether the beam stayed inside the grid (and inside the buffer) all the way.
    """
    column, row = start_column, start_row
    d_column = abs(end_column - column)
    d_row = -abs(end_row - row)
    step_column = 1 if end_column > column else -1
    step_row = 1 if end_row > row else -1
    error = d_column + d_row
    count = 0
    while count < cells.shape[0]:
        if column < 0 or row < 0 or column >= width or row >= height:
            return count, False
        cells[count, 0] = column
        cells[count, 1] = row
        count += 1
        if column == end_column and row == end_row:
            return count, True
        doubled = 2 * error
        if doubled >= d_row:
            error += d_row
            column += step_column
        if doubled <= d_column:
            error += d_column
            row += step_row
    return count, False


def ray_buffer(range_cap: float, resolution: float) -> np.ndarray:
    """A cell buffer for any beam up to ``range_cap`` (Bresenham visits <= 2 L / res cells)."""
    return np.empty((2 * math.ceil(range_cap / resolution) + 4, 2), dtype=np.int64)


@njit(cache=True)
def scan_extent(
    laser_poses: np.ndarray,
    ranges: np.ndarray,
    angles: np.ndarray,
    max_range: float,
    range_cap: float,
    no_return_range: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Where one scan seen from each laser pose (K, 3) reaches, as (min x, min y, max x, max y)
    boxes: each pose's (K, 4) round its position and the ends its beams are traced to (a
    return to it, any other beam to ``no_return_range``, as the map update traces them), and
    one (4,) round the positions and the returns' ends, what a grid must cover.

    The ends are computed as occupancy.integrate_scan computes them, to the bit.
    """
    boxes = np.empty((laser_poses.shape[0], 4))
    mapped = np.array([np.inf, np.inf, -np.inf, -np.inf])
    for particle in range(laser_poses.shape[0]):
        x, y, theta = laser_poses[particle]
        box = boxes[particle]
        box[0], box[1], box[2], box[3] = x, y, x, y
        _extend(mapped, x, y)
        for beam in range(ranges.shape[0]):
            returned = beam_returns(ranges[beam], max_range, range_cap)
            length = ranges[beam] if returned else no_return_range
            heading = theta + angles[beam]
            end_x, end_y = x + length * math.cos(heading), y + length * math.sin(heading)
            _extend(box, end_x, end_y)
            if returned:
                _extend(mapped, end_x, end_y)
    return boxes, mapped


@njit(cache=True, inline="always")
def _extend(box: np.ndarray, x: float, y: float) -> None:
    box[0], box[1] = min(box[0], x), min(box[1], y)
    box[2], box[3] = max(box[2], x), max(box[3], y)


def laser_poses_of(robot_poses: np.ndarray, laser_offset: np.ndarray) -> np.ndarray:
    """World poses (K, 3) of the laser mounted at ``laser_offset`` (x, y, theta in base_link)."""
    cos, sin = np.cos(robot_poses[:, 2]), np.sin(robot_poses[:, 2])
    out = np.empty_like(robot_poses)
    out[:, 0] = robot_poses[:, 0] + cos * laser_offset[0] - sin * laser_offset[1]
    out[:, 1] = robot_poses[:, 1] + sin * laser_offset[0] + cos * laser_offset[1]
    out[:, 2] = robot_poses[:, 2] + laser_offset[2]
    return out
