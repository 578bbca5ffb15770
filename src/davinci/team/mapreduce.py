"""A team build as MapReduce: one ordinary FastSLAM map task per robot batch, then the team reduce.

Map: each batch's islands run :func:`davinci.slam.mapreduce.run_map_task` over that batch's
stream (task meta ``batch``), exactly a single robot's one-pass run, all batches in parallel.
Reduce (:func:`run_team_reduce`): each batch's islands are ranked as a single run's are, the best
particle's path is taken, and :func:`davinci.team.fusion.fuse_batches` puts all the paths into one
map. Same records in, same ``team_reduction`` record out, on every backend.

Refining a base map, a second job follows, the continuation (:mod:`davinci.team.continuation`):
its map tasks (:func:`plan_continuation_tasks`, meta ``continue_from``: the batch's placed start
pose) run each batch's FastSLAM again on top of the base map, which reaches them as the job's
base map (the distributed cache on YARN), and its reduce renders the best particles' paths onto
the base map. :func:`run_team_task` and :func:`run_team_reduce` tell the two jobs apart by their
records.

``team_reduction`` record: meta ``report`` (the fusion's), ``robots``, ``islands`` (stats per
batch), ``resolution``, ``origin``; arrays ``poses_<b>`` ((N_b, 3) batch b's poses in the map
frame) and ``occupancy`` ((H, W) int8, -1 unknown or 0..100 percent, as nav_msgs/OccupancyGrid).
"""

from __future__ import annotations

import time
from collections import defaultdict
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from davinci.io import ScanStream
from davinci.maps import OccupancyMap
from davinci.slam.config import SlamConfig
from davinci.slam.mapreduce import (
    Progress,
    island_stats,
    plan_first_pass,
    rank_islands,
    run_map_task,
    selected_path,
)
from davinci.slam.records import decode_record, encode_record
from davinci.team.config import TeamConfig

if TYPE_CHECKING:
    from davinci.team.fusion import Batch, TeamMap

# Registration, continuation and fusion (scipy.ndimage, scipy.spatial, GTSAM: 0.6 s of CPU and
# some 25 MiB) are imported by the functions that use them: every single-robot map task runs
# through run_team_task, and would load them for nothing.


def plan_team_tasks(config: SlamConfig, streams: Sequence[ScanStream]) -> list[bytes]:
    """Every batch's map task records (its islands), one pass each."""
    if config.pass_count != 1:
        raise ValueError(
            f"a team build maps each batch in one pass (passes=1), got passes={config.passes}"
        )
    tasks = []
    for batch, stream in enumerate(streams):
        if len(stream) == 0:
            raise ValueError(f"{stream.robot} ({stream.source}): no scans to map")
        tasks += plan_first_pass(config, len(stream), batch)
    return tasks


def plan_continuation_tasks(
    config: SlamConfig,
    streams: Sequence[ScanStream],
    starts: Sequence[np.ndarray],
    base: OccupancyMap,
) -> list[bytes]:
    """The continuation's map task records: every batch's islands again, each to start at the
    batch's placed start pose (``starts``, base map frame) on the base map's lattice."""
    config = config.with_changes(resolution=base.resolution, size=None)
    tasks = []
    for batch, (stream, start) in enumerate(zip(streams, starts, strict=True)):
        for record in plan_first_pass(config, len(stream), batch):
            meta, _ = decode_record(record, "map_task")
            tasks.append(encode_record({**meta, "continue_from": np.asarray(start).tolist()}))
    return tasks


def is_continuation(record: bytes, kind: str) -> bool:
    """Whether a ``map_task`` or ``island`` record belongs to a continuation."""
    return "continue_from" in decode_record(record, kind, [])[0]


def run_team_task(
    record: bytes,
    scans: ScanStream,
    base: OccupancyMap | None,
    progress: Progress | None = None,
    threads: int = 1,
) -> bytes:
    """Any map task: a FastSLAM pass's or a team batch's, or a continuation on ``base``."""
    if not is_continuation(record, "map_task"):
        return run_map_task(record, scans, progress, threads)
    if base is None:
        raise ValueError("a continuation task needs the base map it continues from")
    from davinci.team.continuation import run_continuation_task

    return run_continuation_task(record, scans, base, progress, threads)


def _islands_by_batch(records: Sequence[bytes], batches: int) -> dict[int, list[bytes]]:
    by_batch: dict[int, list[bytes]] = defaultdict(list)
    for record in records:
        meta, _ = decode_record(record, "island", [])
        by_batch[meta.get("batch", 0)].append(record)
    if sorted(by_batch) != list(range(batches)):
        raise ValueError(f"team reduce needs batches 0..{batches - 1}, got {sorted(by_batch)}")
    return by_batch


def _selected_batches(
    by_batch: dict[int, list[bytes]], streams: Sequence[ScanStream]
) -> list[Batch]:
    """Every batch with its best particle's path."""
    from davinci.team.fusion import Batch

    return [
        Batch(stream.robot, stream, selected_path(by_batch[index]))
        for index, stream in enumerate(streams)
    ]


def continue_on_base(
    by_batch: dict[int, list[bytes]],
    streams: Sequence[ScanStream],
    config: SlamConfig,
    base: OccupancyMap,
) -> TeamMap:
    """The continuation's best particles' paths, the map they render onto ``base``, and how
    well each path fits the base map where it overlaps it."""
    from davinci.registration import GlobalMatcher
    from davinci.team.continuation import base_match_scores
    from davinci.team.fusion import TeamMap, render

    began = time.perf_counter()
    batches = _selected_batches(by_batch, streams)
    matcher = GlobalMatcher(base)
    entries = [
        {
            "robot": batch.name,
            "scans": len(batch.stream),
            **base_match_scores(matcher, batch.stream, batch.path),
        }
        for batch in batches
    ]
    paths = [batch.path for batch in batches]
    occupancy = render(batches, paths, config, base)
    report = {"batches": entries, "seconds": {"reduce": time.perf_counter() - began}}
    return TeamMap(paths, occupancy, report)


def run_team_reduce(
    records: Sequence[bytes],
    streams: Sequence[ScanStream],
    team_config: TeamConfig,
    base: OccupancyMap | None = None,
) -> bytes:
    """All batches' ``island`` records (any order) -> the ``team_reduction`` record: the team
    reduce, or the continuation's if the islands are a continuation's."""
    by_batch = _islands_by_batch(records, len(streams))
    config = SlamConfig.from_dict(decode_record(records[0], "island", [])[0]["config"])
    if is_continuation(records[0], "island"):
        if base is None:
            raise ValueError("a continuation's reduce needs the base map it continues from")
        team = continue_on_base(by_batch, streams, config, base)
    else:
        from davinci.team.fusion import fuse_batches

        team = fuse_batches(_selected_batches(by_batch, streams), config, team_config, base)
    meta = {
        "kind": "team_reduction",
        "config": config.to_dict(),
        "robots": [stream.robot for stream in streams],
        "report": team.report,
        "islands": [island_stats(rank_islands(by_batch[b])[0]) for b in range(len(streams))],
        "resolution": team.occupancy.resolution,
        "origin": list(team.occupancy.origin),
    }
    arrays = {f"poses_{index}": poses for index, poses in enumerate(team.poses)}
    arrays["occupancy"] = team.occupancy.data
    return encode_record(meta, arrays)


def decode_team_reduction(record: bytes) -> tuple[dict, list[np.ndarray], OccupancyMap]:
    """(meta, each batch's poses, the map) of a ``team_reduction`` record."""
    meta, arrays = decode_record(record, "team_reduction")
    poses = [arrays[f"poses_{index}"] for index in range(len(meta["robots"]))]
    occupancy = OccupancyMap(arrays["occupancy"], meta["resolution"], tuple(meta["origin"]))
    return meta, poses, occupancy
