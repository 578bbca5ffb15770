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
from davinci.pipeline.team import run_team_mapping, scans_to_filter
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
    total = scans_to_filter(streams, config, base_map is not None)
    done = 0
    where = ""

    def report() -> None:
        message = f"FastSLAM: {done}/{total} particle-island scans{where}"
        if done >= total and (len(streams) > 1 or base_map is not None):
            message = f"registering {len(streams)} robot batch(es) into one map"
        progress(0.95 * done / total, message)

    def scans_processed(count: int) -> None:
        nonlocal done
        done += count
        report()

    def application_submitted(application) -> None:
        nonlocal where  # hadoop: the job status names the YARN application and its page
        where = f" (YARN {application.application_id}: {application.tracking_url})"
        report()

    if hasattr(backend, "on_application"):
        backend.on_application = application_submitted

    if len(streams) == 1 and base_map is None:
        result = run_mapping(streams[0], config, backend, scans_processed)
        progress(0.97, "writing map files")
        write_outputs(outdir, result)
        return
    team = run_team_mapping(streams, config, backend, base_map=base_map, progress=scans_processed)
    progress(0.97, "writing map files")
    write_team_outputs(outdir, team)
