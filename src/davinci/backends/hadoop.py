"""The Hadoop backend: each FastSLAM pass is a MapReduce job on a real YARN cluster.

The same map task and reduce functions as the local backend run inside pydoop tasks
(:mod:`davinci.hadoop.fastslam_job`), so for the same seed and config both backends give the
same trajectory. The scan log is uploaded to HDFS once per content (``inputs/<sha16>/``) unless
it is already there (``source_url``); a stream with no file behind it (a simulation in memory)
is written as a bag first. The map tasks run from this machine's Python environment, packed and
uploaded once per content (``envs/``, :mod:`davinci.hadoop.pyenv`), so no node needs the venv.
Job files live under ``jobs/<run>/`` and are removed when the run
ends or fails; :meth:`HadoopBackend.open_input` reads ``hdfs://`` inputs, and
:meth:`HadoopBackend.publish` moves a finished run's outputs into
``runs/<run>/`` in one rename, so HDFS never shows a partial result.
"""

from __future__ import annotations

import os
import tempfile
import time
import uuid
from collections.abc import Callable
from pathlib import Path, PurePosixPath
from urllib.parse import urlparse

import numpy as np

from davinci.backends import PassJob, TeamJob
from davinci.hadoop.cluster import ClusterConfig
from davinci.hadoop.driver import PassResult, ScanSource, TeamReduce, run_pass_job
from davinci.hadoop.environment import use_cluster
from davinci.hadoop.errors import HadoopError
from davinci.hadoop.monitor import Application
from davinci.hadoop.pyenv import packed_environment
from davinci.io import ScanStream, open_scan_stream
from davinci.io.bag import write_bag
from davinci.maps import OccupancyMap
from davinci.slam.records import decode_record
from davinci.store import BagStore
from davinci.store.bag_info import sha256_of
from davinci.store.hdfs import HdfsArea
from davinci.team.mapreduce import is_continuation

ENVIRONMENT_CACHE = Path.home() / ".cache" / "davinci"
"""Where the packed task environments are kept between runs (one per content)."""
FAULT_ENVIRONMENT = "DAVINCI_FAULT_CRASH_ISLANDS"
"""Comma-separated islands whose first map attempt crashes (fault injection for tests)."""


def _link_name(path: str, batch: int = 0) -> str:
    """``scans`` (a team's batch B: ``scans-B``) plus the log's extensions, which tell
    open_scan_stream its format."""
    return ("scans" if batch == 0 else f"scans-{batch}") + "".join(PurePosixPath(path).suffixes)


class HadoopBackend:
    """Runs passes on the cluster of ``state_dir`` (default: `davinci hadoop`'s).

    ``on_application``, if set, is called with each pass's YARN application (id and tracking
    URL) as soon as it is submitted; ``progress`` gets the scans the map tasks report while the
    job runs.
    """

    name = "hadoop"

    def __init__(
        self,
        state_dir: str | Path | None = None,
        source_url: str | None = None,
        crash_islands: str | None = None,
        map_attempts: int | None = None,
    ) -> None:
        self.cluster = ClusterConfig.load(Path(state_dir) if state_dir else None)
        use_cluster(self.cluster)
        # Connecting checks the NameNode: a dead HDFS fails here, before any work starts.
        self.area = HdfsArea(self.cluster.namenode_uri, root="/davinci")
        if source_url is not None and urlparse(source_url).scheme != "hdfs":
            raise HadoopError(f"source_url must be an hdfs:// URL, got {source_url!r}")
        self.source_url = source_url
        self.faults = (
            os.environ.get(FAULT_ENVIRONMENT, "") if crash_islands is None else crash_islands
        )
        self.map_attempts = map_attempts
        self._downloads = tempfile.TemporaryDirectory(prefix="davinci-hdfs-input-")
        self.run_id = f"{time.strftime('%Y%m%d-%H%M%S')}-{uuid.uuid4().hex[:8]}"
        self.pass_results: list[PassResult] = []
        self.on_application: Callable[[Application], None] | None = None
        self._source: ScanSource | None = None
        self._environment_uri: str | None = None
        self._sources_by_path: dict[str, str] = {}
        """Local copy -> the hdfs:// input it came from (tasks read the original)."""

    def run_pass(self, job: PassJob, progress: Callable[[int], None] | None = None) -> bytes:
        meta, _ = decode_record(job.tasks[0], "map_task")
        start, stop = meta["window"]
        work = f"jobs/{self.run_id}"
        try:
            if self._source is None:
                self._source = self._scan_source(job.scans, self.source_url)
            result = run_pass_job(
                self.cluster,
                self.area,
                f"{work}/pass-{meta['pass_index']}",
                job.tasks,
                [self._source],
                self._environment(),
                faults=self.faults,
                map_attempts=self.map_attempts,
                job_name=f"davinci-fastslam {self.run_id} pass {meta['pass_index']}",
                expected_scans=(stop - start) * len(job.tasks),
                on_submitted=self.on_application,
                on_scans=progress,
            )
        except BaseException:
            self.area.remove_tree(work)
            raise
        self.pass_results.append(result)
        if decode_record(result.reduction, "reduction")[0]["final"]:
            self.area.remove_tree(work)
        return result.reduction

    def run_team(self, job: TeamJob, progress: Callable[[int], None] | None = None) -> bytes:
        """Every batch's map tasks and the team reduce as one MapReduce job."""
        work = f"jobs/{self.run_id}"
        try:
            sources = [
                self._scan_source(stream, self._sources_by_path.get(stream.source), batch)
                for batch, stream in enumerate(job.streams)
            ]
            base_uri = self._upload_base_map(job.base_map) if job.base_map is not None else None
            result = run_pass_job(
                self.cluster,
                self.area,
                f"{work}/team",
                job.tasks,
                sources,
                self._environment(),
                faults=self.faults,
                map_attempts=self.map_attempts,
                job_name=f"davinci-fastslam {self.run_id} team of {len(sources)}"
                + (" continuation" if is_continuation(job.tasks[0], "map_task") else ""),
                team=TeamReduce(job.team.to_dict(), base_uri),
                # every task maps its whole batch in the one pass
                expected_scans=sum(
                    decode_record(task, "map_task", [])[0]["scan_count"] for task in job.tasks
                ),
                on_submitted=self.on_application,
                on_scans=progress,
            )
        finally:
            self.area.remove_tree(work)
        self.pass_results.append(result)
        return result.reduction

    def open_input(self, path: str, robot: str | None = None) -> ScanStream:
        """Open a local log or bag, or an ``hdfs://`` one (copied here once; tasks read the
        HDFS original)."""
        if urlparse(path).scheme != "hdfs":
            return open_scan_stream(path, robot=robot)
        parsed = urlparse(path)
        area = HdfsArea(f"hdfs://{parsed.netloc}", root="/")
        local = Path(self._downloads.name) / PurePosixPath(parsed.path).name
        if not area.exists(parsed.path.lstrip("/")):
            raise HadoopError(f"{path}: no such file in HDFS")
        area.download(parsed.path.lstrip("/"), local)
        self.source_url = path
        stream = open_scan_stream(local, robot=robot)
        self._sources_by_path[stream.source] = path
        return stream

    def publish(self, output_dir: str | Path) -> str:
        """Copy a finished run's output files to ``runs/<run>/`` in HDFS; returns its URI."""
        partial = f"runs/_partial_{self.run_id}"
        self.area.remove_tree(partial)
        BagStore(self.area).put_tree(partial, output_dir)
        self.area.rename(partial, f"runs/{self.run_id}")
        return f"{self.cluster.namenode_uri}{self.area.path(f'runs/{self.run_id}')}"

    def _scan_source(self, scans: ScanStream, uri: str | None, batch: int = 0) -> ScanSource:
        """The stream's log in HDFS (``uri``, or uploaded now) as batch ``batch`` reads it."""
        uri = uri or self._upload(scans)
        return ScanSource(
            hdfs_uri=uri,
            link_name=_link_name(urlparse(uri).path, batch),
            robot=scans.robot if uri.endswith(".bag") else "",
            count=len(scans),
            first_stamp=scans[0].stamp,
            last_stamp=scans[-1].stamp,
            name=scans.robot,
        )

    def _upload_base_map(self, base_map: OccupancyMap) -> str:
        with tempfile.TemporaryDirectory(prefix="davinci-base-map-") as folder:
            path = Path(folder) / "base_map.npz"
            np.savez(
                path,
                data=base_map.data,
                resolution=base_map.resolution,
                origin=np.asarray(base_map.origin),
            )
            return self._upload_file(path)

    def _environment(self) -> str:
        """The HDFS URI of the tasks' packed Python environment (packed and uploaded once)."""
        if self._environment_uri is None:
            archive = packed_environment(ENVIRONMENT_CACHE)
            key = f"envs/{archive.name}"
            if not self.area.exists(key):
                self.area.write_atomic(key, archive)
            self._environment_uri = f"{self.cluster.namenode_uri}{self.area.path(key)}"
        return self._environment_uri

    def _upload(self, scans: ScanStream) -> str:
        local = Path(scans.source)
        if local.is_file():
            return self._upload_file(local)
        with tempfile.TemporaryDirectory(prefix="davinci-scans-") as folder:
            bag = Path(folder) / f"{scans.robot}.bag"
            write_bag(bag, scans, robot=scans.robot)
            return self._upload_file(bag)

    def _upload_file(self, local: Path) -> str:
        key = f"inputs/{sha256_of(local)[:16]}/{local.name}"
        if not self.area.exists(key):
            self.area.write_atomic(key, local)
        return f"{self.cluster.namenode_uri}{self.area.path(key)}"
