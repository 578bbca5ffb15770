"""Batches that cannot make one map get an error naming them (issue 12, point 6)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import QUICK_CONFIG

from davinci.backends import get_backend
from davinci.io import ScanStream
from davinci.maps import OccupancyMap
from davinci.pipeline.team import run_team_mapping
from davinci.sim import simulate
from davinci.team.fusion import TeamError


def test_a_batch_from_another_building_is_named(intel_pair: list[ScanStream]) -> None:
    elsewhere = simulate("warehouse", seed=3, robot="visitor", route_fraction=0.3).stream
    with pytest.raises(TeamError, match=r"visitor \(simulated warehouse.*could not be placed"):
        run_team_mapping([intel_pair[0], elsewhere], QUICK_CONFIG, get_backend("local"))


def test_a_base_map_of_another_building_refuses_the_batch(intel_pair: list[ScanStream]) -> None:
    corridor = np.full((200, 200), 0, np.int8)
    corridor[::20, :] = 100  # parallel walls: a building Intel is not
    base = OccupancyMap(corridor, 0.05, (0.0, 0.0, 0.0))
    with pytest.raises(TeamError, match=r"robot2 .* the base map"):
        run_team_mapping([intel_pair[1]], QUICK_CONFIG, get_backend("local"), base_map=base)


def test_an_empty_batch_and_two_batches_of_one_name_are_refused(
    intel_pair: list[ScanStream],
) -> None:
    empty = intel_pair[0][:0]
    empty.robot = "robot3"
    with pytest.raises(ValueError, match=r"robot3 .*no scans"):
        run_team_mapping([intel_pair[0], empty], QUICK_CONFIG, get_backend("local"))
    twin = intel_pair[1][:]
    twin.robot = "robot1"
    with pytest.raises(ValueError, match=r"two batches are named 'robot1'"):
        run_team_mapping([intel_pair[0], twin], QUICK_CONFIG, get_backend("local"))
