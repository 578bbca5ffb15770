"""Occupancy grid mapping with known poses (Probabilistic Robotics Table 9.1).

FastSLAM maps every particle while it localizes; once the poses are known (a team's optimised
trajectories, a reference path) the map is this: each scan integrated at its pose with the same
inverse sensor model as the particles' maps (:mod:`davinci.slam.occupancy`). A particle's map is
its scans integrated along its own path, so re-rendering a run from its trajectory gives back the
selected particle's map cell for cell.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from davinci.io import ScanStream
from davinci.slam.config import SlamConfig
from davinci.slam.grid import LOG_ODDS, GridGeometry
from davinci.slam.island import Island, IslandFilter
from davinci.slam.tiles import ParticleMaps


def map_with_known_poses(
    batches: Sequence[tuple[ScanStream, np.ndarray]],
    config: SlamConfig,
    lattice: GridGeometry | None = None,
) -> tuple[np.ndarray, GridGeometry]:
    """The map of every ``(stream, poses)`` batch, ``poses`` (N, 3) the base pose of each scan.

    Returns the (H, W) int8 log-odds (in 1/LOG_ODDS_SCALE) and the grid's geometry. ``lattice``
    is a grid to start from: its origin and resolution fix where the cell boundaries lie (another
    map's, to compare or merge the two cell by cell); the grid grows by whole tiles as needed.
    """
    island = Island.starting_at(np.zeros(3), 1)
    if lattice is not None:
        island.geometry = lattice
        island.maps = ParticleMaps.empty(1, lattice)
    unused = np.random.default_rng(0)  # mapping samples nothing
    for stream, poses in batches:
        poses = np.asarray(poses, dtype=np.float64)
        if poses.shape != (len(stream), 3):
            raise ValueError(
                f"{stream.source}: {len(stream)} scans need (N, 3) poses, got {poses.shape}"
            )
        mapper = IslandFilter(island, config, stream.max_range, stream.laser_offset, unused)
        for scan, pose in zip(stream, poses, strict=True):
            island.poses[0] = pose
            if island.geometry is None:
                mapper.start_maps(scan)
            mapper.update_maps(scan)
    if island.geometry is None:
        raise ValueError("no scans to map")
    return island.maps.dense(0, island.geometry)[..., LOG_ODDS], island.geometry
