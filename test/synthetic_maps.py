"""Synthetic maps for the matcher's tests: walls scanned by a perfect 180-beam laser."""

from __future__ import annotations

import math

import numpy as np

from davinci.io import Scan, ScanStream
from davinci.maps import OccupancyMap
from davinci.registration import scan_points
from davinci.sim.raycast import cast_rays
from davinci.sim.world import box
from davinci.slam.config import SlamConfig
from davinci.slam.grid import LOG_ODDS_SCALE
from davinci.slam.known_poses import map_with_known_poses

ANGLES = np.radians(np.arange(-90.0, 90.0, 1.0))
CORRIDOR_WALLS = np.array(box(0.0, 0.0, 40.0, 2.0))
"""A straight corridor 40 m long and 2 m wide, closed at both ends."""
CORRIDOR_POSES = np.array([[x, 1.0, 0.0] for x in range(2, 40, 2)] + [[20.0, 1.0, math.pi]])
"""Where the corridor's map was scanned from."""


def room_map(walls: np.ndarray, poses: np.ndarray) -> tuple:
    """A map of ``walls`` scanned by a perfect laser from ``poses``."""
    ranges = cast_rays(poses, ANGLES, walls, 30.0)
    stream = ScanStream(
        "room",
        80.0,
        scans=[
            Scan(float(k), np.where(np.isinf(r), 80.0, r), ANGLES, pose)
            for k, (r, pose) in enumerate(zip(ranges, poses, strict=True))
        ],
    )
    log_odds, grid = map_with_known_poses([(stream, poses)], SlamConfig(resolution=0.05))
    origin = (grid.origin_x, grid.origin_y, 0.0)
    return OccupancyMap.from_log_odds(log_odds / LOG_ODDS_SCALE, grid.resolution, origin), stream


def corridor_ranges(walls: np.ndarray, truth: np.ndarray, reach: float = 8.0) -> np.ndarray:
    """The ranges (ANGLES) seen at ``truth`` by a laser that sees ``reach`` metres (the
    corridor's ends are far): inf for no return."""
    return cast_rays(truth[None], ANGLES, walls, reach)[0]


def corridor_scan(walls: np.ndarray, truth: np.ndarray, reach: float = 8.0) -> np.ndarray:
    """The points of corridor_ranges in the robot's frame."""
    ranges = corridor_ranges(walls, truth, reach)
    return scan_points(ranges, ANGLES, 80.0)
