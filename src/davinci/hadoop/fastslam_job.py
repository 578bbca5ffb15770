"""FastSLAM as a pydoop MapReduce application: the module every map and reduce task runs.

One job is one pass. Its input is a text file in HDFS with one line per map task, the base64
of a ``map_task`` record, split one line per map (NLineInputFormat), so each map task runs one
particle island: :func:`davinci.slam.mapreduce.run_map_task` over the scan log, which YARN
localizes from HDFS through the distributed cache and which is read with rosbags (bags) or the
CARMEN reader. Map output goes through the shuffle (pickled by pydoop) to a single reducer that
runs :func:`davinci.slam.mapreduce.run_reduce` and writes the ``reduction`` record (base64) to
the job's output in HDFS. Each map also reports when it ran, for the benchmark's overheads.

Job configuration (``-D``) read here:

- ``davinci.scans.file``: name of the localized scan log in the task's working directory
- ``davinci.scans.robot``: robot whose scans to read from a bag ("" for CARMEN logs)
- ``davinci.scans.count``, ``davinci.scans.first``, ``davinci.scans.last``: how many scans the
  run plans for, and the stamps of the first and last, checked so a task never maps other data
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

import pydoop.mapreduce.api as api
import pydoop.mapreduce.pipes as pipes

import davinci
from davinci.io import ScanStream, open_scan_stream
from davinci.slam.mapreduce import run_map_task, run_reduce
from davinci.slam.records import decode_record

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


def load_scans(conf: Any) -> ScanStream:
    """The localized scan log, cut to the planned scans and checked against the planned stamps."""
    name = conf.get("davinci.scans.file")
    stream = open_scan_stream(name, robot=conf.get("davinci.scans.robot", "") or None)
    count = int(conf.get("davinci.scans.count"))
    if len(stream) < count:
        raise ValueError(f"{name}: {len(stream)} scans, the run planned {count}")
    stream = stream[:count]
    first, last = float(conf.get("davinci.scans.first")), float(conf.get("davinci.scans.last"))
    if abs(stream[0].stamp - first) > 1e-6 or abs(stream[-1].stamp - last) > 1e-6:
        raise ValueError(f"{name}: scans are not the ones the run planned (stamps differ)")
    return stream


class IslandMapper(api.Mapper):
    """One particle island over its pass window."""

    def __init__(self, context: Any) -> None:
        super().__init__(context)
        self.scans: ScanStream | None = None

    def map(self, context: Any) -> None:
        started = time.time()
        conf = context.job_conf
        task = base64.b64decode(context.value)
        meta, _ = decode_record(task, "map_task")
        crash_if_injected(conf, meta["island_index"])
        if self.scans is None:
            self.scans = load_scans(conf)
        done = context.get_counter("DAvinCi", "SCANS_FILTERED")

        def progress(count: int) -> None:
            context.increment_counter(done, count)
            context.progress()  # pydoop talks to the Java side at most once a second

        island = run_map_task(task, self.scans, progress)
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
            reduction = run_reduce(list(context.values))
            context.emit(REDUCTION_KEY, base64.b64encode(reduction).decode("ascii"))
        elif context.key == TIMING_KEY:
            context.emit(TIMING_KEY, json.dumps([json.loads(value) for value in context.values]))


def main() -> None:
    """pydoop's entry point (``pydoop submit --entry-point main``)."""
    pipes.run_task(pipes.Factory(IslandMapper, reducer_class=PassReducer))
