"""A synthetic room seen by a perfect laser: geometry every SLAM model test can check against."""

from __future__ import annotations

import numpy as np

from davinci.slam.grid import GridGeometry
from davinci.slam.occupancy import ScanUpdate, integrate_scans_with, tiles_a_beam_crosses
from davinci.slam.tiles import ParticleMaps

ROOM = (0.0, 0.0, 6.0, 4.0)
"""A 6 m x 4 m box room; its corners pin down x, y and heading of a scan."""
ANGLES = np.radians(np.arange(-90.0, 90.0, 1.0))
RESOLUTION = 0.05
HIT, MISS, LIMIT = 9, -1, 120


def room_ranges(pose: np.ndarray, angles: np.ndarray = ANGLES) -> np.ndarray:
    """Exact ranges from ``pose`` (inside ROOM) to its walls along each beam."""
    x0, y0, x1, y1 = ROOM
    heading = pose[2] + angles
    dx, dy = np.cos(heading), np.sin(heading)
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.where(dx > 0, (x1 - pose[0]) / dx, (x0 - pose[0]) / dx)
        ty = np.where(dy > 0, (y1 - pose[1]) / dy, (y0 - pose[1]) / dy)
    return np.fmin(np.abs(tx), np.abs(ty))


def scan_into(
    maps: ParticleMaps,
    geometry: GridGeometry,
    pose,
    ranges,
    angles,
    cap: float = 30.0,
    limit: int = LIMIT,
    max_range: float = 80.0,
    no_return_range: float | None = None,
    obstacle: int = HIT,
) -> None:
    """Map one scan from laser ``pose`` into every map of ``maps``; a beam without a return
    clears up to ``no_return_range`` (default: the cap) and stops before a cell of log-odds
    ``obstacle`` or more (default: one hit's)."""
    poses = np.tile(np.asarray(pose, dtype=np.float64), (len(maps), 1))
    writers = maps.writers(1, maps.tables.size, tiles_a_beam_crosses(cap, geometry.resolution))
    update = ScanUpdate(
        np.asarray(ranges, dtype=np.float64),
        np.asarray(angles, dtype=np.float64),
        max_range,
        cap,
        cap if no_return_range is None else no_return_range,
        obstacle,
        HIT,
        MISS,
        limit,
    )
    integrate_scans_with(
        maps, writers[0], slice(0, len(maps)), np.array(geometry.to_list()), poses, update
    )
    maps.settle(writers)


def room_map() -> tuple[ParticleMaps, GridGeometry]:
    """One map of ROOM from three exact scans."""
    geometry = GridGeometry(-1.0, -1.0, RESOLUTION, 160, 120)
    maps = ParticleMaps.empty(1, geometry)
    for pose in ([2.0, 2.0, 0.0], [3.0, 1.5, 2.5], [4.0, 2.5, -1.5]):
        scan_into(maps, geometry, pose, room_ranges(np.array(pose)), ANGLES)
    return maps, geometry
