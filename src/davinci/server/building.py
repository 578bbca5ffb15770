"""What a map job runs: FastSLAM over the selected bags, written as ``davinci map`` writes it.

One robot's bags are one FastSLAM run; bags of several robots, or bags that refine a served map,
are a team build (:func:`davinci.pipeline.team.run_team_mapping`).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from davinci.backends import Backend
from davinci.io import ScanStream
from davinci.maps import OccupancyMap
from davinci.pipeline.outputs import write_outputs, write_team_outputs
from davinci.pipeline.single import run_mapping
from davinci.pipeline.team import run_team_mapping
from davinci.slam.config import SlamConfig


def build_map_files(
    streams: list[ScanStream],
    settings: dict[str, Any],
    backend: Backend,
    outdir: Path,
    progress: Callable[[float, str], None],
    base_map: OccupancyMap | None = None,
) -> None:
    """Run FastSLAM on each robot's stream with a job's ``settings`` (then the team reduce if
    there are several, or a ``base_map`` to refine); write the map files to ``outdir``."""
    config = SlamConfig.from_dict(settings)
    total = sum(len(stream) for stream in streams) * config.island_count
    done = 0

    def scans_processed(count: int) -> None:
        nonlocal done
        done += count
        message = f"FastSLAM: {done}/{total} particle-island scans"
        if done >= total and (len(streams) > 1 or base_map is not None):
            message = f"registering {len(streams)} robot batch(es) into one map"
        progress(0.95 * done / total, message)

    if len(streams) == 1 and base_map is None:
        result = run_mapping(streams[0], config, backend, scans_processed)
        progress(0.97, "writing map files")
        write_outputs(outdir, result)
        return
    team = run_team_mapping(streams, config, backend, base_map=base_map, progress=scans_processed)
    progress(0.97, "writing map files")
    write_team_outputs(outdir, team)
