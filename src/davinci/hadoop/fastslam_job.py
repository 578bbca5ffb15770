"""FastSLAM as a pydoop MapReduce application: the module every map and reduce task runs.

One job is one pass. Its input is a text file in HDFS with one line per map task, the base64
of a ``map_task`` record, split one line per map (NLineInputFormat), so each map task runs one
particle island: :func:`davinci.slam.mapreduce.run_map_task` over the scan log, which YARN
localizes from HDFS through the distributed cache and which is read with rosbags (bags) or the
CARMEN reader. Map output goes through the shuffle (pickled by pydoop) to a single reducer that
runs :func:`davinci.slam.mapreduce.run_reduce` and writes the ``reduction`` record (base64) to
the job's output in HDFS. Each map also reports when it ran, for the benchmark's overheads.

A team build is one job too: each map task reads its own batch's log (task meta ``batch``) and
the reducer runs :func:`davinci.team.mapreduce.run_team_reduce` over all batches. Refining a
base map, a second such job continues each batch's FastSLAM on the base map, which its map tasks
read from the distributed cache as the reducer does.

Job configuration (``-D``) read here, for each batch B (0 for a single robot's run):

- ``davinci.scans.batches``: how many batches (scan logs) the job reads
- ``davinci.scans.B.file``: name of the localized scan log in the task's working directory
- ``davinci.scans.B.robot``: robot whose scans to read from a bag ("" for CARMEN logs)
- ``davinci.scans.B.name``: the batch's robot name in the team (a CARMEN log names none)
- ``davinci.scans.B.count``, ``davinci.scans.B.first``, ``davinci.scans.B.last``: how many scans
  the run plans for, and the stamps of the first and last, checked so a task never maps other data
- ``davinci.reduce``: ``team`` for the team reduce, with ``davinci.team.config`` (JSON) and
  ``davinci.base_map.file`` (the localized base map, "" for none)
- ``davinci.fault.crash_islands``: comma-separated island indices whose first attempt exits
  abruptly (fault injection: YARN must retry them)
"""

from __future__ import annotations

import base64
import json
import os
import socket
import sys
import time
from typing import Any

import numpy as np
import pydoop.mapreduce.api as api
import pydoop.mapreduce.pipes as pipes

import davinci
from davinci.io import ScanStream, open_scan_stream
from davinci.maps import OccupancyMap
from davinci.slam.mapreduce import run_reduce
from davinci.slam.records import decode_record
from davinci.team.config import TeamConfig
from davinci.team.mapreduce import is_continuation, run_team_reduce, run_team_task

ISLAND_KEY = "island"
TIMING_KEY = "timing"
REDUCTION_KEY = "reduction"
CRASH_EXIT_CODE = 86


def attempt_number(conf: Any) -> int:
    """0 for a task's first attempt: the last field of ``attempt_<job>_m_<task>_<attempt>``."""
    return int(conf.get("mapreduce.task.attempt.id", "attempt_0_0_m_0_0").rsplit("_", 1)[1])


def crash_if_injected(conf: Any, island_index: int) -> None:
    islands = conf.get("davinci.fault.crash_islands", "")
    chosen = {int(i) for i in islands.split(",") if i.strip()}
    if island_index in chosen and attempt_number(conf) == 0:
        # An abrupt death, as a killed or crashed process: no clean-up, no error report.
        os._exit(CRASH_EXIT_CODE)


def load_scans(conf: Any, batch: int = 0) -> ScanStream:
    """Batch ``batch``'s localized scan log, cut to the planned scans and checked against the
    planned stamps."""
    key = f"davinci.scans.{batch}."
    name = conf.get(key + "file")
    robot = conf.get(key + "robot", "") or None
    stream = open_scan_stream(name, robot=robot)
    count = int(conf.get(key + "count"))
    if len(stream) < count:
        raise ValueError(f"{name}: {len(stream)} scans, the run planned {count}")
    stream = stream[:count]
    first, last = float(conf.get(key + "first")), float(conf.get(key + "last"))
    if abs(stream[0].stamp - first) > 1e-6 or abs(stream[-1].stamp - last) > 1e-6:
        raise ValueError(f"{name}: scans are not the ones the run planned (stamps differ)")
    stream.robot = conf.get(key + "name", "") or stream.robot
    return stream


def load_base_map(conf: Any) -> OccupancyMap | None:
    """The localized base map a team job refines, if any."""
    name = conf.get("davinci.base_map.file", "")
    if not name:
        return None
    with np.load(name, allow_pickle=False) as saved:
        return OccupancyMap(saved["data"], float(saved["resolution"]), tuple(saved["origin"]))


class IslandMapper(api.Mapper):
    """One particle island over its pass window."""

    def __init__(self, context: Any) -> None:
        super().__init__(context)
        self.scans: dict[int, ScanStream] = {}

    def map(self, context: Any) -> None:
        started = time.time()
        conf = context.job_conf
        task = base64.b64decode(context.value)
        meta, _ = decode_record(task, "map_task")
        crash_if_injected(conf, meta["island_index"])
        batch = meta.get("batch", 0)
        if batch not in self.scans:
            self.scans[batch] = load_scans(conf, batch)
        done = context.get_counter("DAvinCi", "SCANS_FILTERED")

        def progress(count: int) -> None:
            context.increment_counter(done, count)
            context.progress()  # pydoop talks to the Java side at most once a second

        # A continuation's task maps its batch on top of the base map (from the cache).
        base = load_base_map(conf) if is_continuation(task, "map_task") else None
        island = run_team_task(task, self.scans[batch], base, progress)
        context.emit(ISLAND_KEY, island)
        timing = {
            "island": meta["island_index"],
            "attempt": attempt_number(conf),
            "host": socket.gethostname(),
            # Which NodeManager ran it, and the Python it ran with (the shipped environment).
            "node": f"{os.environ.get('NM_HOST')}:{os.environ.get('NM_PORT')}",
            "python": sys.executable,
            "davinci": davinci.__file__,
            "started": started,
            "finished": time.time(),
        }
        context.emit(TIMING_KEY, json.dumps(timing))


class PassReducer(api.Reducer):
    """All islands of the pass -> the reduction record; the map timings passed through."""

    def reduce(self, context: Any) -> None:
        if context.key == ISLAND_KEY:
            conf = context.job_conf
            if conf.get("davinci.reduce", "") == "team":
                batches = int(conf.get("davinci.scans.batches"))
                streams = [load_scans(conf, batch) for batch in range(batches)]
                team = TeamConfig.from_dict(json.loads(conf.get("davinci.team.config")))
                reduction = run_team_reduce(
                    list(context.values), streams, team, load_base_map(conf)
                )
            else:
                reduction = run_reduce(list(context.values))
            context.emit(REDUCTION_KEY, base64.b64encode(reduction).decode("ascii"))
        elif context.key == TIMING_KEY:
            context.emit(TIMING_KEY, json.dumps([json.loads(value) for value in context.values]))


def main() -> None:
    """pydoop's entry point (``pydoop submit --entry-point main``)."""
    pipes.run_task(pipes.Factory(IslandMapper, reducer_class=PassReducer))
