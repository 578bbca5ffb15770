"""A* on the 8-connected grid of a costmap (Hart, Nilsson & Raphael 1968; ROS global_planner).

Moving between neighbouring cells costs the step length (1 or sqrt 2 cells) times
``1 + cost_weight * cost / 252`` of the cell entered, so paths keep clear of walls where room
allows (navfn/global_planner add the cell cost the same way). The octile distance is an admissible
heuristic for that cost, so the path found is optimal. A diagonal step needs both cells beside it
free, so consecutive path cells always see each other (davinci.planning.smoothing). Compiled
with numba, it stops at the goal and expands few cells; scipy.sparse.csgraph.dijkstra, which
cannot stop at the goal or use a heuristic, sweeps the whole free space per query
(davinci.bench.planning measures both).
"""

from __future__ import annotations

import heapq
import math

import numpy as np
from numba import njit

SQRT2 = math.sqrt(2.0)
NEIGHBOURS = np.array(
    [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)], dtype=np.int64
)
"""(d_row, d_col) of the 8 neighbours."""


@njit(cache=True)
def _octile(row: int, col: int, goal_row: int, goal_col: int) -> float:
    dr, dc = abs(row - goal_row), abs(col - goal_col)
    return max(dr, dc) + (SQRT2 - 1.0) * min(dr, dc)


@njit(cache=True, nogil=True)  # plans of a batch search on several cores at once
def _astar(blocked, weights, start, goal, neighbours):
    height, width = blocked.shape
    g = np.full(height * width, np.inf)
    parent = np.full(height * width, -1, dtype=np.int64)
    closed = np.zeros(height * width, dtype=np.bool_)
    start_index = start[0] * width + start[1]
    goal_index = goal[0] * width + goal[1]
    g[start_index] = 0.0
    heap = [(_octile(start[0], start[1], goal[0], goal[1]), start_index)]
    expanded = 0
    while heap:
        _, index = heapq.heappop(heap)
        if closed[index]:
            continue
        closed[index] = True
        expanded += 1
        if index == goal_index:
            break
        row, col = index // width, index % width
        for k in range(8):
            nr, nc = row + neighbours[k, 0], col + neighbours[k, 1]
            if nr < 0 or nr >= height or nc < 0 or nc >= width or blocked[nr, nc]:
                continue
            diagonal = neighbours[k, 0] != 0 and neighbours[k, 1] != 0
            if diagonal and (blocked[row, nc] or blocked[nr, col]):
                continue  # no squeezing between two blocked cells past their shared corner
            step = SQRT2 if diagonal else 1.0
            candidate = g[index] + step * weights[nr, nc]
            neighbour = nr * width + nc
            if candidate < g[neighbour]:
                g[neighbour] = candidate
                parent[neighbour] = index
                heapq.heappush(heap, (candidate + _octile(nr, nc, goal[0], goal[1]), neighbour))
    if not closed[goal_index]:
        return np.empty((0, 2), dtype=np.int64), expanded
    count = 1
    index = goal_index
    while index != start_index:
        index = parent[index]
        count += 1
    cells = np.empty((count, 2), dtype=np.int64)
    index = goal_index
    for position in range(count - 1, -1, -1):
        cells[position, 0] = index % width
        cells[position, 1] = index // width
        index = parent[index]
    return cells, expanded


def step_weights(cost: np.ndarray, cost_weight: float) -> np.ndarray:
    """Per-cell multiplier of the step length: 1 + cost_weight * cost / 252 (>= 1)."""
    return 1.0 + cost_weight * np.minimum(cost, 252).astype(np.float64) / 252.0


def astar(
    blocked: np.ndarray, weights: np.ndarray, start: tuple[int, int], goal: tuple[int, int]
) -> tuple[np.ndarray, int]:
    """Cheapest 8-connected path between (col, row) cells, as (N, 2) (col, row) from start to
    goal (empty if none), and the number of cells expanded. Both ends must be free."""
    cells, expanded = _astar(
        blocked,
        weights,
        np.array([start[1], start[0]], dtype=np.int64),
        np.array([goal[1], goal[0]], dtype=np.int64),
        NEIGHBOURS,
    )
    return cells, int(expanded)
