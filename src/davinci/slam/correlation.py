"""Map matching by correlation (Probabilistic Robotics Sec. 6.5, eq. 6.36): the paper's weight.

The scan is turned into a local map on the cells it touches (traced cells 0 = free, endpoint 1 =
occupied) and correlated with the global map's occupancy probabilities on the same cells:

    rho = sum (m - m_bar)(m_loc - m_loc_bar) / sqrt(sum (m - m_bar)^2 * sum (m_loc - m_loc_bar)^2),

each map centred on its own mean (the Pearson form: eq. 6.36's common mean of both maps turns
rho negative while the global map's free space is still near the prior 0.5, as it is with a
weak l_free); the measurement likelihood is max(rho, 0) (eq. 6.37).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from davinci.slam.grid import LOG_ODDS, LOG_ODDS_SCALE
from davinci.slam.raycast import beam_returns, cell_of, trace_cells
from davinci.slam.tiles import cell_value


@njit(cache=True)
def map_correlation(
    table: np.ndarray,
    tiles: np.ndarray,
    lattice: np.ndarray,
    laser_pose: np.ndarray,
    ranges: np.ndarray,
    angles: np.ndarray,
    max_range: float,
    range_cap: float,
    cells: np.ndarray,
) -> float:
    """Correlation coefficient rho between the scan's local map and one particle's map (tile
    ``table``; ``lattice`` = origin x, y, resolution, width, height), in [-1, 1]."""
    origin_x, origin_y, resolution = lattice[0], lattice[1], lattice[2]
    width, height = int(lattice[3]), int(lattice[4])
    start_column, start_row = cell_of(laser_pose[0], laser_pose[1], origin_x, origin_y, resolution)
    count = 0
    sum_map = sum_local = sum_map2 = sum_local2 = sum_product = 0.0
    for beam in range(ranges.shape[0]):
        reading = ranges[beam]
        returned = beam_returns(reading, max_range, range_cap)
        length = reading if returned else range_cap
        heading = laser_pose[2] + angles[beam]
        end_column, end_row = cell_of(
            laser_pose[0] + length * math.cos(heading),
            laser_pose[1] + length * math.sin(heading),
            origin_x,
            origin_y,
            resolution,
        )
        traced, reached = trace_cells(
            start_column, start_row, end_column, end_row, width, height, cells
        )
        for index in range(traced):
            local = 1.0 if (reached and returned and index == traced - 1) else 0.0
            stored = cell_value(table, tiles, cells[index, 1], cells[index, 0], LOG_ODDS)
            value = stored / LOG_ODDS_SCALE
            occupancy = 1.0 - 1.0 / (1.0 + math.exp(value))
            count += 1
            sum_map += occupancy
            sum_local += local
            sum_map2 += occupancy * occupancy
            sum_local2 += local * local
            sum_product += occupancy * local
    if count == 0:
        return 0.0
    covariance = sum_product - sum_map * sum_local / count
    spread_map = sum_map2 - sum_map * sum_map / count
    spread_local = sum_local2 - sum_local * sum_local / count
    if spread_map <= 0.0 or spread_local <= 0.0:
        return 0.0
    return covariance / math.sqrt(spread_map * spread_local)
