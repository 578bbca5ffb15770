"""The Intel Research Lab map the planning tests and benchmark plan on, without running a SLAM.

Occupancy grid mapping with known poses (Probabilistic Robotics Table 9.1,
davinci.slam.known_poses): the raw Intel scans integrated at the poses of
``intel-reference.txt`` (GMapping's trajectory for the log).
"""

from __future__ import annotations

from pathlib import Path

from davinci.io.carmen import read_carmen_stream
from davinci.io.trajectory import read_trajectory
from davinci.maps import OccupancyMap, read_map_server, write_map_server
from davinci.slam.config import SlamConfig
from davinci.slam.grid import LOG_ODDS_SCALE
from davinci.slam.known_poses import map_with_known_poses


def map_at_poses(log: str | Path, poses_path: str | Path, resolution: float = 0.05) -> OccupancyMap:
    """The occupancy grid of a CARMEN log's scans laid at the poses of a trajectory file
    (``timestamp x y theta``, one row per scan, in the log's order)."""
    stream = read_carmen_stream(log)
    poses = read_trajectory(poses_path)
    log_odds, geometry = map_with_known_poses(
        [(stream, poses[:, 1:4])], SlamConfig(resolution=resolution)
    )
    origin = (geometry.origin_x, geometry.origin_y, 0.0)
    return OccupancyMap.from_log_odds(log_odds / LOG_ODDS_SCALE, resolution, origin)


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
