"""A team build as MapReduce: one ordinary FastSLAM map task per robot batch, then the team reduce.

Map: each batch's islands run :func:`davinci.slam.mapreduce.run_map_task` over that batch's
stream (task meta ``batch``), exactly a single robot's one-pass run, all batches in parallel.
Reduce (:func:`run_team_reduce`): each batch's islands are ranked as a single run's are, the best
particle's path is taken, and :func:`davinci.team.fusion.fuse_batches` puts all the paths into one
map. Same records in, same ``team_reduction`` record out, on every backend.

``team_reduction`` record: meta ``report`` (the fusion's), ``robots``, ``islands`` (stats per
batch), ``resolution``, ``origin``; arrays ``poses_<b>`` ((N_b, 3) batch b's poses in the map
frame) and ``occupancy`` ((H, W) int8, -1 unknown or 0..100 percent, as nav_msgs/OccupancyGrid).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence

import numpy as np

from davinci.io import ScanStream
from davinci.maps import OccupancyMap
from davinci.slam.config import SlamConfig
from davinci.slam.mapreduce import island_stats, plan_first_pass, rank_islands, selected_path
from davinci.slam.records import decode_record, encode_record
from davinci.team.config import TeamConfig
from davinci.team.fusion import Batch, fuse_batches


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


def run_team_reduce(
    records: Sequence[bytes],
    streams: Sequence[ScanStream],
    team_config: TeamConfig,
    base: OccupancyMap | None = None,
) -> bytes:
    """All batches' ``island`` records (any order) -> the ``team_reduction`` record."""
    by_batch: dict[int, list[bytes]] = defaultdict(list)
    for record in records:
        meta, _ = decode_record(record, "island", [])
        by_batch[meta.get("batch", 0)].append(record)
    if sorted(by_batch) != list(range(len(streams))):
        raise ValueError(f"team reduce needs batches 0..{len(streams) - 1}, got {sorted(by_batch)}")
    config = SlamConfig.from_dict(decode_record(records[0], "island", [])[0]["config"])
    batches = [
        Batch(stream.robot, stream, selected_path(by_batch[index]))
        for index, stream in enumerate(streams)
    ]
    team = fuse_batches(batches, config, team_config, base)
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
