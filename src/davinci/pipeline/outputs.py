"""The files a mapping run leaves behind: map_server map, picture, trajectory and report."""

from __future__ import annotations

import json
import time
from pathlib import Path

from davinci.io.trajectory import write_trajectory
from davinci.maps import OccupancyMap, render_png, write_map_server
from davinci.pipeline.single import MappingResult


def occupancy_map(result: MappingResult) -> OccupancyMap:
    geometry = result.geometry
    return OccupancyMap.from_log_odds(
        result.log_odds, geometry.resolution, (geometry.origin_x, geometry.origin_y, 0.0)
    )


def write_outputs(directory: str | Path, result: MappingResult) -> dict[str, Path]:
    """Write map.yaml + map.pgm, map.png (trajectory drawn), trajectory.txt and report.json.

    The report records how long writing the other files took.
    """
    began = time.perf_counter()
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    grid = occupancy_map(result)
    yaml_path, pgm_path = write_map_server(directory, grid)
    png_path = render_png(directory / "map.png", grid, [result.trajectory])
    trajectory_path = directory / "trajectory.txt"
    config = result.report["config"]
    write_trajectory(
        trajectory_path,
        result.trajectory,
        comment=f"davinci map --mode {config['mode']} --particles {config['particles']} "
        f"--seed {config['seed']}: selected particle's path, one pose per scan of "
        f"{result.report['source']}",
    )
    result.report["wall_seconds"]["write"] = time.perf_counter() - began
    report_path = directory / "report.json"
    report_path.write_text(json.dumps(result.report, indent=2) + "\n")
    return {
        "yaml": yaml_path,
        "pgm": pgm_path,
        "png": Path(png_path),
        "trajectory": trajectory_path,
        "report": report_path,
    }
