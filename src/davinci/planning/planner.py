"""One global plan on a costmap: checks, goal snapping, A*, smoothing, and why a request fails.

The steps of navfn / global_planner's ``makePlan``: the start must be a free cell of the map; a
goal in a blocked cell moves to the nearest free cell within ``tolerance``; start and goal must lie
in one connected free region (labelled once per costmap with scipy.ndimage.label, so an impossible
request is refused at once instead of after searching a whole region); A* finds the cell path
(davinci.planning.search), line-of-sight shortcuts smooth it without entering a blocked cell
(davinci.planning.smoothing), and it is resampled to about one point per cell.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from davinci.planning.costmap import INSCRIBED, Costmap
from davinci.planning.search import astar, step_weights
from davinci.planning.smoothing import densify, polyline_length, shortcut
from davinci.planning.snapping import nearest_free_cell

DEFAULT_COST_WEIGHT = 0.5
"""How much the inflation cost lengthens a step (0: shortest paths; see search.step_weights)."""
START_OUTSIDE_MAP = "start_outside_map"
START_IN_COLLISION = "start_in_collision"
GOAL_OUTSIDE_MAP = "goal_outside_map"
GOAL_IN_COLLISION = "goal_in_collision"
GOAL_UNREACHABLE = "goal_unreachable"
BAD_REQUEST = "bad_request"


class PlanningError(ValueError):
    """A plan that cannot be made; ``reason`` is one of the codes above, the message says why."""

    def __init__(self, reason: str, message: str) -> None:
        super().__init__(message)
        self.reason = reason


@dataclass(frozen=True)
class Plan:
    points: np.ndarray
    """(N, 2) map-frame x, y from the start to the goal used, about one per cell."""
    goal: tuple[float, float]
    """The goal planned to: the requested one, or the free cell it was moved to."""
    length: float
    """Metres along ``points``."""
    grid_length: float
    """Metres along the 8-connected cell path before smoothing."""
    expanded: int
    """Cells A* expanded."""
    seconds: float


def _regions(costmap: Costmap, allow_unknown: bool) -> np.ndarray:
    def make() -> np.ndarray:
        labels, _ = ndimage.label(~costmap.blocked(allow_unknown), structure=np.ones((3, 3)))
        return labels

    return costmap.derived(("regions", allow_unknown), make)


def _weights(costmap: Costmap, cost_weight: float) -> np.ndarray:
    return costmap.derived(
        ("weights", cost_weight), lambda: step_weights(costmap.cost, cost_weight)
    )


def _point(value: tuple[float, float], what: str) -> np.ndarray:
    point = np.asarray(value, dtype=np.float64).reshape(-1)
    if point.shape != (2,) or not np.all(np.isfinite(point)):
        raise PlanningError(BAD_REQUEST, f"the {what} must be two finite numbers x, y; got {value}")
    return point


def _describe(point: np.ndarray) -> str:
    return f"({point[0]:.2f}, {point[1]:.2f})"


def make_plan(
    costmap: Costmap,
    start: tuple[float, float],
    goal: tuple[float, float],
    *,
    tolerance: float = 0.0,
    allow_unknown: bool = False,
    cost_weight: float = DEFAULT_COST_WEIGHT,
) -> Plan:
    """The plan from ``start`` to ``goal`` (map-frame metres); PlanningError saying why not."""
    began = time.perf_counter()
    start_point, goal_point = _point(start, "start"), _point(goal, "goal")
    if not (math.isfinite(tolerance) and tolerance >= 0):
        raise PlanningError(BAD_REQUEST, f"tolerance must be >= 0 metres, got {tolerance}")
    blocked = costmap.blocked(allow_unknown)
    start_cell, goal_cell = costmap.cells_of(np.array([start_point, goal_point]))
    if not costmap.contains(start_cell):
        raise PlanningError(START_OUTSIDE_MAP, f"start {_describe(start_point)} is off the map")
    if not costmap.contains(goal_cell):
        raise PlanningError(GOAL_OUTSIDE_MAP, f"goal {_describe(goal_point)} is off the map")
    if blocked[start_cell[1], start_cell[0]]:
        raise PlanningError(START_IN_COLLISION, _blocked_reason(costmap, start_cell, "start"))
    goal_used = goal_point
    if blocked[goal_cell[1], goal_cell[0]]:
        free_cell, distance = nearest_free_cell(costmap, goal_cell, allow_unknown)
        if distance > tolerance:
            raise PlanningError(
                GOAL_IN_COLLISION,
                f"{_blocked_reason(costmap, goal_cell, 'goal')}; the nearest free cell is "
                f"{distance:.2f} m away, beyond the tolerance of {tolerance:.2f} m",
            )
        goal_cell, goal_used = free_cell, costmap.centres_of(free_cell[None])[0]
    unreachable = PlanningError(
        GOAL_UNREACHABLE,
        f"goal {_describe(goal_used)} is unreachable from start {_describe(start_point)}: "
        f"no collision-free path for a robot of radius {costmap.radius:.2f} m"
        + ("" if allow_unknown else " through known cells"),
    )
    regions = _regions(costmap, allow_unknown)
    if regions[start_cell[1], start_cell[0]] != regions[goal_cell[1], goal_cell[0]]:
        raise unreachable
    cells, expanded = astar(blocked, _weights(costmap, cost_weight), start_cell, goal_cell)
    if len(cells) == 0:  # one region by corners only, which no step may cut
        raise unreachable
    grid_points = np.vstack(
        [
            costmap.occupancy.world_to_grid(start_point[None]),
            cells[1:-1] + 0.5,
            costmap.occupancy.world_to_grid(goal_used[None]),
        ]
    )
    smoothed = shortcut(blocked, grid_points)
    points = densify(costmap.occupancy.grid_to_world(smoothed), costmap.resolution)
    return Plan(
        points=points,
        goal=(float(goal_used[0]), float(goal_used[1])),
        length=polyline_length(points),
        grid_length=polyline_length(costmap.centres_of(cells)),
        expanded=expanded,
        seconds=time.perf_counter() - began,
    )


def _blocked_reason(costmap: Costmap, cell: np.ndarray, what: str) -> str:
    centre = costmap.centres_of(cell[None])[0]
    if costmap.cost[cell[1], cell[0]] >= INSCRIBED:
        return (
            f"the {what} {_describe(centre)} is in collision: within {costmap.radius:.2f} m "
            "(the robot's radius) of an obstacle"
        )
    return f"the {what} {_describe(centre)} is in unknown space (allow_unknown is off)"
