"""Occupancy grid mapping with known poses (Probabilistic Robotics Table 9.1): no particles.

Given where every scan was taken (a reference trajectory, or the poses a pose graph optimised),
the map is the log-odds sum of the inverse sensor model over all scans, exactly as one FastSLAM
particle builds its own map (davinci.slam.occupancy), so it matches the maps SLAM serves.
"""

from __future__ import annotations

import numpy as np

from davinci.io import ScanStream
from davinci.maps import OccupancyMap
from davinci.slam.config import SlamConfig
from davinci.slam.grid import LOG_ODDS, LOG_ODDS_SCALE, TILE, GridGeometry, to_fixed_log_odds
from davinci.slam.likelihood_field import beam_returns
from davinci.slam.occupancy import integrate_scans
from davinci.slam.raycast import beam_endpoints, laser_poses_of, ray_buffer
from davinci.slam.tiles import ParticleMaps


def map_with_known_poses(
    stream: ScanStream, poses: np.ndarray, config: SlamConfig | None = None
) -> OccupancyMap:
    """The occupancy map of ``stream``'s scans taken at ``poses`` (N, 3) of base_link.

    ``config`` gives the resolution, the inverse sensor model and the range cap (SlamConfig's
    defaults when None).
    """
    config = config or SlamConfig()
    poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    if len(poses) != len(stream) or len(stream) == 0:
        raise ValueError(f"need one pose per scan: {len(poses)} poses for {len(stream)} scans")
    laser_poses = laser_poses_of(poses, stream.laser_offset)
    points = [laser_poses[:, :2]]
    for scan, laser_pose in zip(stream, laser_poses, strict=True):
        returns = beam_returns(scan.ranges, stream.max_range, config.range_cap)
        points.append(beam_endpoints(laser_pose[None], scan.ranges[returns], scan.angles[returns]))
    start = GridGeometry.centred(*poses[0, :2], config.resolution, TILE, TILE)
    geometry = start.grown_to_cover(np.concatenate(points))
    maps = ParticleMaps.empty(1, geometry)
    maps.reserve(maps.tables[0].size)
    lattice = np.array(geometry.to_list())
    cells = ray_buffer(config.range_cap, config.resolution)
    hit, miss = to_fixed_log_odds(config.log_odds_hit), to_fixed_log_odds(config.log_odds_miss)
    limit = to_fixed_log_odds(config.log_odds_limit)
    for scan, laser_pose in zip(stream, laser_poses, strict=True):
        integrate_scans(
            maps.tables,
            maps.tiles,
            maps.references,
            maps.pool,
            lattice,
            laser_pose[None],
            scan.ranges,
            scan.angles,
            stream.max_range,
            config.range_cap,
            hit,
            miss,
            limit,
            cells,
        )
    log_odds = maps.dense(0, geometry)[:, :, LOG_ODDS].astype(np.float64) / LOG_ODDS_SCALE
    return OccupancyMap.from_log_odds(
        log_odds, geometry.resolution, (geometry.origin_x, geometry.origin_y, 0.0)
    )
