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
from davinci.team.mapreduce import (
    decode_team_reduction,
    plan_continuation_tasks,
    plan_team_tasks,
)
from davinci.team.se2 import path_change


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


def scans_to_filter(streams: Sequence[ScanStream], config: SlamConfig, refining: bool) -> int:
    """What ``progress`` of :func:`run_team_mapping` adds up to: every batch's scans once per
    island, twice if the batches refine a base map (the first pass, then the continuation)."""
    return sum(len(stream) for stream in streams) * config.island_count * (2 if refining else 1)


def continue_from_base(
    streams: Sequence[ScanStream],
    config: SlamConfig,
    backend: Backend,
    team: TeamConfig,
    base_map: OccupancyMap,
    placed: Sequence[np.ndarray],
    progress: Callable[[int], None] | None = None,
) -> tuple[list[np.ndarray], OccupancyMap, dict[str, Any]]:
    """The continuation job: each batch's FastSLAM again on top of ``base_map`` from its
    ``placed`` start; (its paths, the map, its report with how far it moved each path)."""
    began = time.perf_counter()
    tasks = plan_continuation_tasks(config, streams, [path[0] for path in placed], base_map)
    meta, poses, occupancy = decode_team_reduction(
        backend.run_team(TeamJob(tasks, list(streams), team, base_map), progress)
    )
    report = meta["report"]
    for entry, before, after in zip(report["batches"], placed, poses, strict=True):
        change = path_change(before, after)
        entry["shift_from_placed_m"], entry["turn_from_placed_deg"] = change
    report.update(
        ran=True,
        map_tasks=len(tasks),
        islands=dict(zip(meta["robots"], meta["islands"], strict=True)),
    )
    report["seconds"]["job"] = time.perf_counter() - began
    return poses, occupancy, report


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

    ``base_map``: a served map that the batches refine (its frame is kept): once the team
    reduce has placed them in it, their FastSLAM continues from it
    (:mod:`davinci.team.continuation`). ``progress`` is called with the scans processed,
    summed over batches and islands (a whole run reports :func:`scans_to_filter`).
    """
    streams = list(streams)
    unique_robot_names(streams)
    team = team or TeamConfig()
    began = time.perf_counter()
    job = TeamJob(plan_team_tasks(config, streams), streams, team, base_map)
    meta, poses, occupancy = decode_team_reduction(backend.run_team(job, progress))
    continuation: dict[str, Any] = {"ran": False}
    if base_map is not None:
        poses, occupancy, continuation = continue_from_base(
            streams, config, backend, team, base_map, poses, progress
        )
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
        "continuation": continuation,
        "islands": dict(zip(meta["robots"], meta["islands"], strict=True)),
        "wall_seconds": {"mapping": time.perf_counter() - began},
        "peak_rss_mib": peak_rss_mib(),
    }
    return TeamResult(trajectories, occupancy, report)
