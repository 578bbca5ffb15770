"""Occupancy grids in log-odds: lattice geometry, fixed-point storage, growing with the data.

A cell holds CHANNELS int8 values. Its log-odds, in units of 1/LOG_ODDS_SCALE (Probabilistic
Robotics Sec. 9.2 keeps l = log(p / (1 - p)); fixed point takes a quarter of float32's memory and
packs well into task records). Beside it, the mean position of the beam endpoints that hit the
cell (x, y offsets from the cell centre, in 1/HIT_OFFSET_SCALE cells) and the number of hits
averaged, as GMapping keeps them: they give the scan matcher sub-cell precision at a coarse
resolution. Array index [row, column] = [y, x], row 0 at the origin's y (as nav_msgs/OccupancyGrid).
Grids grow by whole tiles of TILE x TILE cells, the unit in which particles share their maps
(davinci.slam.tiles).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

LOG_ODDS_SCALE = 10.0
"""Stored value = round(log-odds * LOG_ODDS_SCALE): 0.1 steps, +-12.7 at most in int8."""
HIT_OFFSET_SCALE = 250.0
"""Stored hit offset = round(offset in cells * HIT_OFFSET_SCALE), offset in [-0.5, 0.5]."""
LOG_ODDS, HIT_X, HIT_Y, HIT_COUNT = 0, 1, 2, 3
"""Channels of a cell: log-odds, mean hit offset x, mean hit offset y, hits averaged (0: none)."""
CHANNELS = 4
TILE_SHIFT = 4
TILE = 1 << TILE_SHIFT
"""Cells per side of a tile. 16 x 16 x 4 channels = 1 KiB: small enough that a scan copies
little of a shared map, large enough that a particle's tile table stays tiny."""

GROWTH_MARGIN = 2.0
"""Metres added beyond the data whenever a grid must grow: growing stays rare (a few dozen times
on Intel) while every particle's map carries little unused border."""


def to_fixed_log_odds(log_odds: float) -> int:
    return round(log_odds * LOG_ODDS_SCALE)


@dataclass(frozen=True)
class GridGeometry:
    """Where a grid lies in the world: the corner of cell (0, 0), cell size and cell counts."""

    origin_x: float
    origin_y: float
    resolution: float
    width: int
    height: int

    @classmethod
    def centred(
        cls, x: float, y: float, resolution: float, width: int, height: int
    ) -> GridGeometry:
        """A width x height grid centred on (x, y)."""
        return cls(
            x - width * resolution / 2, y - height * resolution / 2, resolution, width, height
        )

    @property
    def shape(self) -> tuple[int, int]:
        return (self.height, self.width)

    def cells_of(self, points: np.ndarray) -> np.ndarray:
        """(N, 2) integer (column, row) of world points (N, 2)."""
        origin = np.array([self.origin_x, self.origin_y])
        return np.floor((np.asarray(points) - origin) / self.resolution).astype(np.int64)

    def covers(self, points: np.ndarray) -> bool:
        cells = self.cells_of(points)
        return bool(
            len(cells) == 0
            or (
                cells.min() >= 0
                and cells[:, 0].max() < self.width
                and cells[:, 1].max() < self.height
            )
        )

    def grown_to_cover(self, points: np.ndarray, margin: float = GROWTH_MARGIN) -> GridGeometry:
        """The smallest grid on this lattice covering this one and ``points`` plus ``margin``,
        grown by whole tiles."""
        pad = math.ceil(margin / self.resolution)
        cells = self.cells_of(points)
        low = np.minimum((cells.min(axis=0) - pad) // TILE * TILE, 0)
        high = -(-(cells.max(axis=0) + pad + 1) // TILE) * TILE  # rounded up
        high = np.maximum(high, [self.width, self.height])
        return GridGeometry(
            self.origin_x + int(low[0]) * self.resolution,
            self.origin_y + int(low[1]) * self.resolution,
            self.resolution,
            int(high[0] - low[0]),
            int(high[1] - low[1]),
        )

    def union(self, other: GridGeometry) -> GridGeometry:
        """The smallest grid covering both (``other`` must lie on the same lattice)."""
        column, row = other.offset_in(self)
        low_column, low_row = min(column, 0), min(row, 0)
        high_column = max(column + other.width, self.width)
        high_row = max(row + other.height, self.height)
        return GridGeometry(
            self.origin_x + low_column * self.resolution,
            self.origin_y + low_row * self.resolution,
            self.resolution,
            high_column - low_column,
            high_row - low_row,
        )

    def offset_in(self, larger: GridGeometry) -> tuple[int, int]:
        """(column, row) of this grid's cell (0, 0) inside ``larger`` (same lattice)."""
        return (
            round((self.origin_x - larger.origin_x) / self.resolution),
            round((self.origin_y - larger.origin_y) / self.resolution),
        )

    def to_list(self) -> list[float]:
        return [self.origin_x, self.origin_y, self.resolution, self.width, self.height]

    @classmethod
    def from_list(cls, values: list[float] | np.ndarray) -> GridGeometry:
        ox, oy, resolution, width, height = (float(v) for v in values)
        return cls(ox, oy, resolution, int(width), int(height))
