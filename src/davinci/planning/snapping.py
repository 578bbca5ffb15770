"""Where a request's goal goes when it lies in a blocked cell: the nearest free cell, within the
request's tolerance (nav_msgs/GetPlan's ``tolerance``: "if the goal is obstructed, how many metres
the planner can relax the constraint in x and y before failing").

One Euclidean distance transform of the blocked mask (scipy.ndimage.distance_transform_edt with
``return_indices``) gives every cell its nearest free cell at once; it is kept with the costmap.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from davinci.planning.costmap import Costmap


def _nearest_free(costmap: Costmap, allow_unknown: bool) -> tuple[np.ndarray, np.ndarray]:
    def make() -> tuple[np.ndarray, np.ndarray]:
        blocked = costmap.blocked(allow_unknown)
        if blocked.all():
            return np.full(blocked.shape, np.inf), np.zeros((2, *blocked.shape), dtype=np.int64)
        distance, indices = ndimage.distance_transform_edt(blocked, return_indices=True)
        return distance * costmap.resolution, indices

    return costmap.derived(("nearest_free", allow_unknown), make)


def nearest_free_cell(
    costmap: Costmap, cell: np.ndarray, allow_unknown: bool
) -> tuple[np.ndarray, float]:
    """The free (col, row) cell nearest ``cell`` and its distance in metres (0 if ``cell`` is
    free, inf if no cell is)."""
    distance, indices = _nearest_free(costmap, allow_unknown)
    col, row = int(cell[0]), int(cell[1])
    nearest = np.array([indices[1, row, col], indices[0, row, col]], dtype=np.int64)
    return nearest, float(distance[row, col])
