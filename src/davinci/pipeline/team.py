"""Building one map from a team's batches (or refining a served map with new ones) on a backend."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from davinci.backends import Backend, TeamJob
from davinci.io import ScanStream
from davinci.maps import OccupancyMap
from davinci.pipeline.single import peak_rss_mib
from davinci.slam.config import SlamConfig
from davinci.team.config import TeamConfig
from davinci.team.mapreduce import decode_team_reduction, plan_team_tasks


@dataclass
class TeamResult:
    """Every robot's path in the common map frame, the map, and how the run went."""

    trajectories: dict[str, np.ndarray]
    """Robot -> (N, 4) ``timestamp x y theta`` for every scan of its batch."""
    occupancy: OccupancyMap
    report: dict[str, Any]


def unique_robot_names(streams: Sequence[ScanStream]) -> None:
    """Refuse two batches of one robot name: the team's trajectory file tells robots apart by it."""
    seen: dict[str, str] = {}
    for stream in streams:
        if stream.robot in seen:
            raise ValueError(
                f"two batches are named {stream.robot!r} ({seen[stream.robot]} and "
                f"{stream.source}): give each robot its own name"
            )
        seen[stream.robot] = stream.source


def run_team_mapping(
    streams: Sequence[ScanStream],
    config: SlamConfig,
    backend: Backend,
    *,
    team: TeamConfig | None = None,
    base_map: OccupancyMap | None = None,
    progress: Callable[[int], None] | None = None,
) -> TeamResult:
    """FastSLAM on every batch as parallel map tasks, then the team reduce into one map.

    ``base_map``: a served map that the batches refine (its frame is kept). ``progress`` is
    called with the scans processed, summed over batches and islands (a whole run reports
    ``sum(len(stream)) * config.island_count``).
    """
    streams = list(streams)
    unique_robot_names(streams)
    team = team or TeamConfig()
    began = time.perf_counter()
    job = TeamJob(plan_team_tasks(config, streams), streams, team, base_map)
    meta, poses, occupancy = decode_team_reduction(backend.run_team(job, progress))
    trajectories = {
        stream.robot: np.column_stack([stream.stamps(), batch_poses])
        for stream, batch_poses in zip(streams, poses, strict=True)
    }
    report = {
        "config": config.to_dict(),
        "backend": backend.name,
        "robots": meta["robots"],
        "sources": [stream.source for stream in streams],
        "scans": {stream.robot: len(stream) for stream in streams},
        "particles": config.particles,
        "map_tasks": len(job.tasks),
        "resolution": occupancy.resolution,
        "refines_base_map": base_map is not None,
        "team": meta["report"],
        "islands": dict(zip(meta["robots"], meta["islands"], strict=True)),
        "wall_seconds": {"mapping": time.perf_counter() - began},
        "peak_rss_mib": peak_rss_mib(),
    }
    return TeamResult(trajectories, occupancy, report)
