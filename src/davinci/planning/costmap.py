"""The inflated costmap a robot of a given footprint radius plans on, as ROS costmap_2d builds it.

Costs follow costmap_2d's inflation layer (``InflationLayer::computeCost``): a cell holding an
obstacle is LETHAL (254); a cell whose centre lies within the robot's inscribed radius of one is
INSCRIBED (253) — the robot's centre there means a collision; farther out the cost decays as
``252 * exp(-cost_scaling * (d - radius))`` up to ``inflation_radius``, then is FREE (0). The
distance d to the nearest obstacle cell comes from one exact Euclidean distance transform
(scipy.ndimage.distance_transform_edt) instead of costmap_2d's wave-front. Cells are classified
as map_server's trinary mode does: occupied above 65 %, free below 25 %, unknown otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy import ndimage

from davinci.maps import OccupancyMap

FREE, INSCRIBED, LETHAL = 0, 253, 254
MAX_DECAY_COST = 252
OCCUPIED_PERCENT = 65
FREE_PERCENT = 25
DEFAULT_COST_SCALING = 10.0
"""costmap_2d's default ``cost_scaling_factor`` (1/m)."""
DEFAULT_INFLATION_MARGIN = 0.3
"""Metres of decaying cost beyond the inscribed radius (costmap_2d: inflation_radius 0.55 for a
0.25 m robot)."""


@dataclass(frozen=True)
class Costmap:
    """Per-cell cost (uint8, row 0 at the origin as in OccupancyMap) and which cells are unknown."""

    cost: np.ndarray
    unknown: np.ndarray
    resolution: float
    origin: tuple[float, float, float]
    radius: float
    _derived: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def shape(self) -> tuple[int, int]:
        return self.cost.shape

    @cached_property
    def occupancy(self) -> OccupancyMap:
        """A map carrying this costmap's lattice (for world <-> grid conversions)."""
        return OccupancyMap(np.zeros((1, 1), dtype=np.int8), self.resolution, self.origin)

    def blocked(self, allow_unknown: bool = False) -> np.ndarray:
        """Cells the robot's centre may not enter: within its radius of an obstacle, and unknown
        cells unless ``allow_unknown`` (computed once per flag)."""
        key = ("blocked", allow_unknown)
        if key not in self._derived:
            mask = self.cost >= INSCRIBED
            if not allow_unknown:
                mask = mask | self.unknown
            self._derived[key] = mask
        return self._derived[key]

    def derived(self, key: object, make) -> object:
        """A value computed from this costmap once (connected regions, nearest free cells)."""
        if key not in self._derived:
            self._derived[key] = make()
        return self._derived[key]

    def cells_of(self, points: np.ndarray) -> np.ndarray:
        """(N, 2) integer (col, row) of map-frame points."""
        return np.floor(self.occupancy.world_to_grid(points)).astype(np.int64)

    def centres_of(self, cells: np.ndarray) -> np.ndarray:
        """(N, 2) map-frame centres of (col, row) cells."""
        return self.occupancy.grid_to_world(np.asarray(cells, dtype=np.float64) + 0.5)

    def contains(self, cell: np.ndarray) -> bool:
        col, row = int(cell[0]), int(cell[1])
        return 0 <= row < self.shape[0] and 0 <= col < self.shape[1]


def inflate(
    occ_map: OccupancyMap,
    radius: float,
    *,
    inflation_radius: float | None = None,
    cost_scaling: float = DEFAULT_COST_SCALING,
) -> Costmap:
    """The costmap of ``occ_map`` for a robot of footprint (inscribed) radius ``radius`` metres.

    ``inflation_radius`` (default radius + DEFAULT_INFLATION_MARGIN) bounds the decaying cost.
    """
    if not (math.isfinite(radius) and radius >= 0):
        raise ValueError(f"footprint radius must be a non-negative number of metres, got {radius}")
    outer = radius + DEFAULT_INFLATION_MARGIN if inflation_radius is None else inflation_radius
    if not (math.isfinite(outer) and outer >= radius):
        raise ValueError(f"inflation radius {outer} must be at least the footprint radius {radius}")
    data = occ_map.data
    occupied = data >= OCCUPIED_PERCENT
    unknown = (data == -1) | ((data >= FREE_PERCENT) & ~occupied)
    if occupied.any():
        distance = ndimage.distance_transform_edt(~occupied) * occ_map.resolution
    else:
        distance = np.full(data.shape, np.inf)
    cost = np.zeros(data.shape, dtype=np.uint8)
    decaying = (distance > radius) & (distance <= outer)
    cost[decaying] = np.floor(
        MAX_DECAY_COST * np.exp(-cost_scaling * (distance[decaying] - radius))
    ).astype(np.uint8)
    cost[distance <= radius] = INSCRIBED
    cost[occupied] = LETHAL
    return Costmap(cost, unknown, occ_map.resolution, occ_map.origin, float(radius))
