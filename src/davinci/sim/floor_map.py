"""A floor plan's walls as the occupancy map a perfect survey of it would give (no SLAM)."""

from __future__ import annotations

import numpy as np

from davinci.maps import OccupancyMap
from davinci.sim.world import distance_to_segments

OCCUPIED, FREE = 100, 0


def floor_map(
    walls: np.ndarray,
    origin: tuple[float, float],
    shape: tuple[int, int],
    resolution: float,
    seen: float,
) -> OccupancyMap:
    """The (rows, columns) ``shape`` grid of ``resolution`` m cells whose cell (0, 0) has its
    lower-left corner at ``origin``: a cell whose centre lies within one cell of a wall of
    ``walls`` (M, 4) is occupied, one within ``seen`` metres of a wall free, the rest unknown.
    Row by row, so that a large map needs one row's distances at a time."""
    rows, columns = shape
    centres_x = origin[0] + (np.arange(columns) + 0.5) * resolution
    data = np.empty(shape, dtype=np.int8)
    for row in range(rows):
        y = origin[1] + (row + 0.5) * resolution
        clearance = distance_to_segments(np.column_stack([centres_x, np.full(columns, y)]), walls)
        data[row] = np.where(clearance < resolution, OCCUPIED, np.where(clearance < seen, FREE, -1))
    return OccupancyMap(data, resolution, (origin[0], origin[1], 0.0))
