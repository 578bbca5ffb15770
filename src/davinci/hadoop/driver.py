"""Submit one FastSLAM pass as a MapReduce job with ``pydoop submit`` and collect its result.

A team build is one such job too: the map tasks of every robot batch, each reading its batch's
scan log, and the team reduce, which reads them all (and the base map it refines).

HDFS layout of a run (under the store root, /davinci)::

    inputs/<sha16>/<file>             a scan log (or a base map), uploaded once per content
    envs/pyenv-<sha16>.tar.gz         the tasks' Python environment, uploaded once per content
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
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from davinci.hadoop.cluster import ClusterConfig
from davinci.hadoop.errors import HadoopError
from davinci.hadoop.fastslam_job import REDUCTION_KEY, TIMING_KEY
from davinci.hadoop.monitor import Application, JobMonitor
from davinci.hadoop.pyenv import LINK_NAME, TASK_PYTHON, task_pythonpath
from davinci.store.hdfs import HdfsArea

JOB_MODULE = "davinci.hadoop.fastslam_job"
NLINE_INPUT = "org.apache.hadoop.mapreduce.lib.input.NLineInputFormat"
COUNTER = re.compile(r"HDFS: Number of bytes (read|written)=(\d+)")
MONITOR_PERIOD_SECONDS = 1.0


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
    tracking_url: str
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
    job_name: str,
    input_path: str,
    output_path: str,
    cache: list[str],
    properties: dict,
    environment: str,
) -> list[str]:
    """``pydoop submit`` of the FastSLAM module; ``environment`` is the HDFS URI of the packed
    Python environment (:mod:`davinci.hadoop.pyenv`) the tasks run from, with the node's own
    ``python3``: nothing of this machine's PATH or PYTHONPATH is passed to the tasks."""
    command = [
        str(Path(sys.executable).with_name("pydoop")),
        "submit",
        "--python-program",
        TASK_PYTHON,
        "--no-override-env",
        "--set-env",
        f"PYTHONPATH={task_pythonpath()}",
        "--entry-point",
        "main",
        "--input-format",
        NLINE_INPUT,
        "--num-reducers",
        "1",
        "--job-name",
        job_name,
        "--cache-archive",
        f"{environment}#{LINK_NAME}",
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
    environment: str,
    faults: str = "",
    map_attempts: int | None = None,
    job_name: str = "davinci-fastslam",
    team: TeamReduce | None = None,
    expected_scans: int = 0,
    on_submitted: Callable[[Application], None] | None = None,
    on_scans: Callable[[int], None] | None = None,
) -> PassResult:
    """Run one pass's map tasks and reduce on YARN (``sources``: the scan log of each batch;
    ``team``: run the team reduce); the job's files stay under ``work_key``.

    While the job runs, ``on_submitted`` gets its YARN application once and ``on_scans`` the
    scans its map tasks have filtered (up to ``expected_scans``), see :class:`JobMonitor`.
    """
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
        environment,
    )
    env = cluster.client_env()
    env["HADOOP_ROOT_LOGGER"] = "INFO,console"  # the job client's counters and application id
    monitor = JobMonitor(cluster, log_path, expected_scans, on_submitted, on_scans)
    submitted = time.time()
    with log_path.open("wb") as log:
        client = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT)
        try:
            while client.poll() is None:
                monitor.poll()
                time.sleep(MONITOR_PERIOD_SECONDS)
        finally:
            if client.poll() is None:  # interrupted: the client goes, not left behind
                client.terminate()
                client.wait()
    finished = time.time()
    log_text = log_path.read_text(errors="replace")
    monitor.poll()  # a job quicker than one period is reported too
    application = monitor.application
    application_id = application.application_id if application else "(not submitted)"
    if client.returncode:
        raise HadoopError(
            f"{job_name}: MapReduce job {application_id} failed (exit {client.returncode}); "
            f"client log {log_path}, task logs {cluster.log_dir / 'containers' / application_id}"
        )
    monitor.finish()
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
        tracking_url=application.tracking_url if application else "",
        hdfs_bytes_read=counters["read"],
        hdfs_bytes_written=counters["written"],
        input_bytes=len(lines),
    )
