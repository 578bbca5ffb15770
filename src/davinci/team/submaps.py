"""Local submaps: the returns of a few metres of one robot's path, in the frame of its middle scan.

What the reduce registers: a single scan of a corridor or of one of several identical rooms fits
many places of a building, the returns of twenty consecutive scans (a few metres of path, which
the robot's own FastSLAM path puts together precisely) rarely do.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from davinci.io import ScanStream
from davinci.registration import scan_points
from davinci.team.config import TeamConfig
from davinci.team.se2 import relative, transform_points


@dataclass(frozen=True)
class Submap:
    centre: int
    """Scan whose pose is the submap's frame."""
    points: np.ndarray
    """(N, 2) returns in that frame, one per voxel, at most ``TeamConfig.max_points``."""


def voxel_points(points: np.ndarray, voxel: float) -> np.ndarray:
    """One point per occupied ``voxel`` square (the first in input order)."""
    if len(points) == 0:
        return points
    _, first = np.unique(np.floor(points / voxel).astype(np.int64), axis=0, return_index=True)
    return points[np.sort(first)]


def submap_at(stream: ScanStream, path: np.ndarray, centre: int, config: TeamConfig) -> Submap:
    """The submap of the ``config.submap_scans`` scans round ``centre``, placed by ``path``
    ((N, 3) base poses of the stream's scans in the robot's own frame)."""
    half = config.submap_scans // 2
    pieces = []
    for index in range(max(0, centre - half), min(len(stream), centre + half + 1)):
        scan = stream[index]
        returns = scan_points(scan.ranges, scan.angles, stream.max_range, stream.laser_offset)
        pieces.append(transform_points(relative(path[centre], path[index]), returns))
    points = voxel_points(np.concatenate(pieces), config.voxel)
    if len(points) > config.max_points:
        points = points[np.linspace(0, len(points) - 1, config.max_points).astype(int)]
    return Submap(centre, points)


def submap_centres(scan_count: int, stride: int, config: TeamConfig) -> list[int]:
    """Centres every ``stride`` scans, each with a whole submap round it where the run allows."""
    half = min(config.submap_scans // 2, (scan_count - 1) // 2)
    return list(range(half, scan_count - half, stride)) or [scan_count // 2]
