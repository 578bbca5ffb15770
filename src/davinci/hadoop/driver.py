"""Submit one FastSLAM pass as a MapReduce job with ``pydoop submit`` and collect its result.

A team build is one such job too: the map tasks of every robot batch, each reading its batch's
scan log, and the team reduce, which reads them all (and the base map it refines).

HDFS layout of a run (under the store root, /davinci)::

    inputs/<sha16>/<file>             a scan log (or a base map), uploaded once per content
    jobs/<run>/pass-<p>/input.txt     one base64 map task record per line
    jobs/<run>/pass-<p>/output/       the reducer's output (committed only if the job succeeds)
"""

from __future__ import annotations

import base64
import json
import re
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from davinci.hadoop.cluster import ClusterConfig
from davinci.hadoop.errors import HadoopError
from davinci.hadoop.fastslam_job import REDUCTION_KEY, TIMING_KEY
from davinci.store.hdfs import HdfsArea

JOB_MODULE = "davinci.hadoop.fastslam_job"
NLINE_INPUT = "org.apache.hadoop.mapreduce.lib.input.NLineInputFormat"
COUNTER = re.compile(r"HDFS: Number of bytes (read|written)=(\d+)")
APPLICATION = re.compile(r"Submitted application (application_\d+_\d+)")


@dataclass(frozen=True)
class ScanSource:
    """The scan log in HDFS as the map tasks see it, and the scans the run plans for."""

    hdfs_uri: str
    link_name: str
    """Name of the localized copy in each task's working directory (keeps the extension)."""
    robot: str
    count: int
    first_stamp: float
    last_stamp: float
    name: str = ""
    """The batch's robot name in a team build (a CARMEN log names no robot)."""


@dataclass(frozen=True)
class TeamReduce:
    """What a team job's reducer reads besides the islands: its settings and the base map."""

    config: dict[str, Any]
    """TeamConfig.to_dict()."""
    base_map_uri: str | None = None
    """hdfs:// URI of the base map (an ``.npz`` of occupancy data, resolution, origin)."""


BASE_MAP_LINK = "base_map.npz"


@dataclass
class PassResult:
    reduction: bytes
    timings: list[dict[str, Any]]
    submitted: float
    finished: float
    application_id: str
    hdfs_bytes_read: int
    hdfs_bytes_written: int
    input_bytes: int

    @property
    def job_overhead(self) -> float:
        """Seconds from submission until the first map task was running."""
        return min(t["started"] for t in self.timings) - self.submitted


def job_properties(
    sources: list[ScanSource],
    task_count: int,
    faults: str,
    map_attempts: int | None,
    team: TeamReduce | None = None,
) -> dict[str, str]:
    properties = {
        "mapreduce.input.lineinputformat.linespermap": "1",
        "mapreduce.job.reduces": "1",
        # A pass of a large log on one island can run for hours with no output until its end.
        "mapreduce.task.timeout": "0",
        "mapreduce.job.running.map.limit": str(task_count),
        "davinci.scans.batches": str(len(sources)),
        "davinci.fault.crash_islands": faults,
    }
    for batch, source in enumerate(sources):
        properties.update(
            {
                f"davinci.scans.{batch}.file": source.link_name,
                f"davinci.scans.{batch}.robot": source.robot,
                f"davinci.scans.{batch}.name": source.name,
                f"davinci.scans.{batch}.count": str(source.count),
                f"davinci.scans.{batch}.first": repr(source.first_stamp),
                f"davinci.scans.{batch}.last": repr(source.last_stamp),
            }
        )
    if team is not None:
        properties["davinci.reduce"] = "team"
        properties["davinci.team.config"] = json.dumps(team.config, separators=(",", ":"))
        properties["davinci.base_map.file"] = BASE_MAP_LINK if team.base_map_uri else ""
    if map_attempts is not None:
        properties["mapreduce.map.maxattempts"] = str(map_attempts)
    return properties


def cache_files(sources: list[ScanSource], team: TeamReduce | None = None) -> list[str]:
    """``URI#link`` of every file the tasks read: each batch's scan log, the base map."""
    files = [f"{source.hdfs_uri}#{source.link_name}" for source in sources]
    if team is not None and team.base_map_uri:
        files.append(f"{team.base_map_uri}#{BASE_MAP_LINK}")
    return files


def submit_command(
    job_name: str, input_path: str, output_path: str, cache: list[str], properties: dict
) -> list[str]:
    command = [
        str(Path(sys.executable).with_name("pydoop")),
        "submit",
        "--python-program",
        sys.executable,
        "--entry-point",
        "main",
        "--input-format",
        NLINE_INPUT,
        "--num-reducers",
        "1",
        "--job-name",
        job_name,
        "--log-level",
        "INFO",
    ]
    for entry in cache:
        command += ["--cache-file", entry]
    for name, value in properties.items():
        command += ["-D", f"{name}={value}"]
    return [*command, JOB_MODULE, input_path, output_path]


def parse_output(text: str) -> tuple[bytes, list[dict[str, Any]]]:
    reduction, timings = None, []
    for line in text.splitlines():
        key, _, value = line.partition("\t")
        if key == REDUCTION_KEY:
            reduction = base64.b64decode(value)
        elif key == TIMING_KEY:
            timings = json.loads(value)
    if reduction is None:
        raise HadoopError("the job's output holds no reduction record")
    return reduction, timings


def run_pass_job(
    cluster: ClusterConfig,
    area: HdfsArea,
    work_key: str,
    tasks: list[bytes],
    sources: list[ScanSource],
    faults: str = "",
    map_attempts: int | None = None,
    job_name: str = "davinci-fastslam",
    team: TeamReduce | None = None,
) -> PassResult:
    """Run one pass's map tasks and reduce on YARN (``sources``: the scan log of each batch;
    ``team``: run the team reduce); the job's files stay under ``work_key``."""
    lines = b"".join(base64.b64encode(task) + b"\n" for task in tasks)
    area.write_atomic(f"{work_key}/input.txt", lines)
    log_path = cluster.log_dir / "jobs" / f"{work_key.replace('/', '_')}.log"
    log_path.parent.mkdir(parents=True, exist_ok=True)
    command = submit_command(
        job_name,
        area.path(f"{work_key}/input.txt"),
        area.path(f"{work_key}/output"),
        cache_files(sources, team),
        job_properties(sources, len(tasks), faults, map_attempts, team),
    )
    env = cluster.client_env()
    env["HADOOP_ROOT_LOGGER"] = "INFO,console"  # the job client's counters and application id
    submitted = time.time()
    with log_path.open("wb") as log:
        result = subprocess.run(command, env=env, stdout=log, stderr=subprocess.STDOUT)
    finished = time.time()
    log_text = log_path.read_text(errors="replace")
    application = APPLICATION.search(log_text)
    application_id = application.group(1) if application else "(not submitted)"
    if result.returncode:
        raise HadoopError(
            f"{job_name}: MapReduce job {application_id} failed (exit {result.returncode}); "
            f"client log {log_path}, task logs {cluster.log_dir / 'containers' / application_id}"
        )
    outputs = [n for n in area.list_dir(f"{work_key}/output") if n.startswith("part-")]
    text = "".join(area.read_bytes(f"{work_key}/output/{n}").decode() for n in outputs)
    reduction, timings = parse_output(text)
    counters = {kind: 0 for kind in ("read", "written")}
    for kind, value in COUNTER.findall(log_text):
        counters[kind] += int(value)
    return PassResult(
        reduction=reduction,
        timings=timings,
        submitted=submitted,
        finished=finished,
        application_id=application_id,
        hdfs_bytes_read=counters["read"],
        hdfs_bytes_written=counters["written"],
        input_bytes=len(lines),
    )
