"""Plans on a small corridor map and on the Intel map: checks, snapping, reasons, smoothing."""

from __future__ import annotations

import numpy as np
import pytest

from davinci.bench.planning import check_pairs, collision_free, random_pairs
from davinci.maps import OccupancyMap
from davinci.planning import PlanningError, inflate, make_plan
from davinci.planning.planner import (
    GOAL_IN_COLLISION,
    GOAL_OUTSIDE_MAP,
    GOAL_UNREACHABLE,
    START_IN_COLLISION,
)


def two_rooms(door: bool = True) -> OccupancyMap:
    """4 m x 2 m at 0.05 m: a wall at x = 2 m with a 0.6 m door (or none), an unknown patch at
    x 2.5..3.5, y 1.25..1.75."""
    data = np.zeros((50, 80), dtype=np.int8)
    data[:, 40] = 100
    data[[0, 39], :] = 100
    data[:, [0, 79]] = 100
    if door:
        data[14:26, 40] = 0
    data[25:35, 50:70] = -1
    return OccupancyMap(data, 0.05, (0.0, 0.0, 0.0))


def test_plan_goes_through_the_door_and_is_smooth_and_clear() -> None:
    costmap = inflate(two_rooms(), 0.15)
    plan = make_plan(costmap, (0.5, 0.5), (3.7, 0.5))
    assert np.allclose(plan.points[0], (0.5, 0.5)) and np.allclose(plan.points[-1], (3.7, 0.5))
    assert collision_free(costmap, costmap.blocked(), plan.points)
    door_crossing = plan.points[np.argmin(np.abs(plan.points[:, 0] - 2.025))]
    assert 0.7 <= door_crossing[1] <= 1.3
    assert plan.length <= plan.grid_length + 1e-9  # shortcuts only shorten
    assert np.max(np.hypot(*np.diff(plan.points, axis=0).T)) <= 0.05 + 1e-9


@pytest.mark.parametrize(
    ("start", "goal", "reason", "words"),
    [
        ((2.02, 0.3), (3.7, 0.5), START_IN_COLLISION, "in collision"),
        ((0.5, 0.5), (2.0, 0.3), GOAL_IN_COLLISION, "beyond the tolerance"),
        ((0.5, 0.5), (9.0, 1.0), GOAL_OUTSIDE_MAP, "off the map"),
        ((0.5, 0.5), (3.0, 1.5), GOAL_IN_COLLISION, "unknown space"),
    ],
)
def test_impossible_requests_say_why(start, goal, reason, words) -> None:
    with pytest.raises(PlanningError, match=words) as caught:
        make_plan(inflate(two_rooms(), 0.15), start, goal)
    assert caught.value.reason == reason


def test_no_door_is_unreachable_and_unknown_allowed_plans() -> None:
    costmap = inflate(two_rooms(door=False), 0.15)
    with pytest.raises(PlanningError, match="unreachable") as caught:
        make_plan(costmap, (0.5, 0.5), (3.7, 0.5))
    assert caught.value.reason == GOAL_UNREACHABLE
    make_plan(inflate(two_rooms(), 0.15), (0.5, 0.5), (3.0, 1.5), allow_unknown=True)


def test_blocked_goal_snaps_within_tolerance() -> None:
    costmap = inflate(two_rooms(), 0.15)
    plan = make_plan(costmap, (0.5, 0.5), (1.0, 0.12), tolerance=0.2)
    assert not costmap.blocked()[tuple(costmap.cells_of(np.array([plan.goal]))[0][::-1])]
    assert 0.05 < np.hypot(plan.goal[0] - 1.0, plan.goal[1] - 0.12) <= 0.2


def test_intel_pairs_agree_with_dijkstra(intel_map: OccupancyMap) -> None:
    """50 random pairs on the Intel map (make bench runs 1000 and times them)."""
    costmap = inflate(intel_map, 0.2)
    checked = check_pairs(costmap, random_pairs(intel_map, 50, seed=1))
    assert checked.planned >= 10 and sum(checked.refused.values()) >= 5
    assert checked.correct, checked
