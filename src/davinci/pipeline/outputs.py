"""The files a mapping run leaves behind: map_server map, picture, trajectory and report."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from davinci.io.trajectory import write_team_trajectory, write_trajectory
from davinci.maps import OccupancyMap, as_served, render_png, write_map_server
from davinci.pipeline.single import MappingResult
from davinci.pipeline.team import TeamResult


def occupancy_map(result: MappingResult) -> OccupancyMap:
    geometry = result.geometry
    return OccupancyMap.from_log_odds(
        result.log_odds, geometry.resolution, (geometry.origin_x, geometry.origin_y, 0.0)
    )


def _write_files(
    directory: str | Path,
    grid: OccupancyMap,
    trajectories: list[np.ndarray],
    write_poses: Any,
    report: dict[str, Any],
) -> dict[str, Path]:
    """map.yaml + map.pgm, map.png (the map as served, each trajectory drawn in its colour),
    trajectory.txt (by ``write_poses(path)``) and report.json, which records how long writing
    the others took."""
    began = time.perf_counter()
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    yaml_path, pgm_path = write_map_server(directory, grid)
    png_path = render_png(directory / "map.png", as_served(grid), trajectories)
    trajectory_path = directory / "trajectory.txt"
    write_poses(trajectory_path)
    report["wall_seconds"]["write"] = time.perf_counter() - began
    report_path = directory / "report.json"
    report_path.write_text(json.dumps(report, indent=2) + "\n")
    return {
        "yaml": yaml_path,
        "pgm": pgm_path,
        "png": Path(png_path),
        "trajectory": trajectory_path,
        "report": report_path,
    }


def write_outputs(directory: str | Path, result: MappingResult) -> dict[str, Path]:
    """Write a single robot's run: its map and its path (``timestamp x y theta`` per scan)."""
    config = result.report["config"]
    comment = (
        f"davinci map --mode {config['mode']} --particles {config['particles']} "
        f"--seed {config['seed']}: selected particle's path, one pose per scan of "
        f"{result.report['source']}"
    )
    return _write_files(
        directory,
        occupancy_map(result),
        [result.trajectory],
        lambda path: write_trajectory(path, result.trajectory, comment=comment),
        result.report,
    )


def write_team_outputs(directory: str | Path, result: TeamResult) -> dict[str, Path]:
    """Write a team's run: the one map, and every robot's path in its frame (``timestamp x y
    theta robot`` per scan), each robot drawn in its own colour."""
    config = result.report["config"]
    comment = (
        f"davinci map --particles {config['particles']} --seed {config['seed']}: "
        f"{len(result.trajectories)} robots ({', '.join(result.trajectories)}) in one map frame, "
        "one pose per scan"
    )
    return _write_files(
        directory,
        result.occupancy,
        list(result.trajectories.values()),
        lambda path: write_team_trajectory(path, result.trajectories, comment=comment),
        result.report,
    )
