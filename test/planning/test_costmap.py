"""Inflation as costmap_2d's inflation layer computes it, on a map with one obstacle cell."""

from __future__ import annotations

import math

import numpy as np
import pytest

from davinci.maps import OccupancyMap
from davinci.planning.costmap import INSCRIBED, LETHAL, MAX_DECAY_COST, inflate


def one_obstacle(size: int = 41) -> OccupancyMap:
    data = np.zeros((size, size), dtype=np.int8)
    data[size // 2, size // 2] = 100
    data[0, :] = -1
    return OccupancyMap(data, 0.05, (0.0, 0.0, 0.0))


def test_lethal_inscribed_and_exponential_decay() -> None:
    costmap = inflate(one_obstacle(), 0.2, inflation_radius=0.5, cost_scaling=10.0)
    centre = 20
    row = costmap.cost[centre]
    assert row[centre] == LETHAL
    for offset in range(1, 5):  # 0.05 .. 0.20 m: within the radius
        assert row[centre + offset] == INSCRIBED
    for offset in range(5, 11):  # 0.25 .. 0.50 m: 252 exp(-10 (d - 0.2))
        expected = math.floor(MAX_DECAY_COST * math.exp(-10.0 * (offset * 0.05 - 0.2)))
        assert row[centre + offset] == pytest.approx(expected, abs=1)
    assert row[centre + 11] == 0
    assert np.all(np.diff(row[centre:].astype(int)) <= 0)


def test_unknown_cells_block_unless_allowed() -> None:
    costmap = inflate(one_obstacle(), 0.1)
    assert costmap.blocked(False)[0].all()
    assert not costmap.blocked(True)[0].any()


def test_bad_radius_is_refused() -> None:
    with pytest.raises(ValueError, match="radius"):
        inflate(one_obstacle(), -0.1)
