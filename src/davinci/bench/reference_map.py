"""The Intel Research Lab map the planning tests and benchmark plan on, without running a SLAM.

Occupancy grid mapping with known poses (Probabilistic Robotics Table 9.1): the raw Intel scans
integrated at the poses of ``intel-reference.txt`` (GMapping's trajectory for the log) with the
very kernel FastSLAM maps with (davinci.slam.occupancy.integrate_scans), one particle.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from davinci.io.carmen import read_carmen_stream
from davinci.io.trajectory import read_trajectory
from davinci.maps import OccupancyMap, read_map_server, write_map_server
from davinci.slam.config import SlamConfig
from davinci.slam.grid import LOG_ODDS, LOG_ODDS_SCALE, GridGeometry, to_fixed_log_odds
from davinci.slam.occupancy import integrate_scans
from davinci.slam.raycast import beam_endpoints, laser_poses_of, ray_buffer
from davinci.slam.tiles import ParticleMaps

MARGIN_M = 1.0


def map_at_poses(log: str | Path, poses_path: str | Path, resolution: float = 0.05) -> OccupancyMap:
    """The occupancy grid of a CARMEN log's scans laid at the poses of a trajectory file
    (``timestamp x y theta``, one row per scan, in the log's order)."""
    stream = read_carmen_stream(log)
    poses = read_trajectory(poses_path)
    if len(poses) != len(stream):
        raise ValueError(
            f"{poses_path} has {len(poses)} poses for the {len(stream)} scans of {log}"
        )
    config = SlamConfig()
    laser_poses = laser_poses_of(poses[:, 1:4], stream.laser_offset)
    cap = config.range_cap
    # The grid spans the returns (beams without one clear space up to the cap, clipped to it).
    ends = [
        beam_endpoints(pose[None], scan.ranges, scan.angles)[
            scan.ranges < min(cap, stream.max_range)
        ]
        for pose, scan in zip(laser_poses, stream, strict=True)
    ]
    points = np.concatenate([*ends, laser_poses[:, :2]])
    low, high = points.min(axis=0) - MARGIN_M, points.max(axis=0) + MARGIN_M
    width, height = np.ceil((high - low) / resolution).astype(int)
    geometry = GridGeometry(float(low[0]), float(low[1]), resolution, int(width), int(height))
    maps = ParticleMaps.empty(1, geometry)
    maps.reserve(maps.tables[0].size)
    cells = ray_buffer(cap, resolution)
    for pose, scan in zip(laser_poses, stream, strict=True):
        integrate_scans(
            maps.tables,
            maps.tiles,
            maps.references,
            maps.pool,
            np.array(geometry.to_list()),
            pose[None],
            scan.ranges,
            scan.angles,
            stream.max_range,
            cap,
            to_fixed_log_odds(config.log_odds_hit),
            to_fixed_log_odds(config.log_odds_miss),
            to_fixed_log_odds(config.log_odds_limit),
            cells,
        )
    log_odds = maps.dense(0, geometry)[:, :, LOG_ODDS].astype(np.float64) / LOG_ODDS_SCALE
    return OccupancyMap.from_log_odds(
        log_odds, resolution, (geometry.origin_x, geometry.origin_y, 0.0)
    )


def cached_map_at_poses(
    cache_dir: Path, log: str | Path, poses_path: str | Path, resolution: float = 0.05
) -> Path:
    """``map.yaml`` of :func:`map_at_poses` under ``cache_dir``, made on first use."""
    yaml_path = Path(cache_dir) / "map.yaml"
    if not yaml_path.exists():
        Path(cache_dir).mkdir(parents=True, exist_ok=True)
        write_map_server(cache_dir, map_at_poses(log, poses_path, resolution))
    read_map_server(yaml_path)  # fails here, not in a test, if the cache is damaged
    return yaml_path
