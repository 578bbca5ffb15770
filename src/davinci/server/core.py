"""The DAvinCi server's logic: bags in the store, map-building jobs, served map versions.

No ROS here: the rospy node (davinci.server.node) and the HTTP gateway are transports that call
these methods and convert their records to messages. Requests that cannot be served raise
:class:`RequestError` with a message meant for the robot or person who sent them.
"""

from __future__ import annotations

import contextlib
import math
import shutil
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from davinci.backends import Backend, get_backend
from davinci.hadoop.errors import HadoopError
from davinci.io import ScanStream, open_scan_stream
from davinci.io.errors import DataError
from davinci.io.stream import concatenate_streams
from davinci.io.trajectory import read_trajectory
from davinci.io.validity import check_usable
from davinci.maps import OccupancyMap
from davinci.names import validate_name
from davinci.registration import Match, Refusal
from davinci.server.jobs import Job, JobQueue
from davinci.server.limits import (
    LimitExceeded,
    Limits,
    check_build_request,
    check_map_extent,
    check_selected_bags,
)
from davinci.server.localization import Hint, LocalizationError, Localizer
from davinci.server.maps import MapRegistry, MapVersion, parse_map_ref
from davinci.slam.config import SlamConfig


class RequestError(ValueError):
    """A request the server cannot serve; the message says why."""


STORE_UNAVAILABLE = "the store is unavailable"
"""How a RequestError caused by the store's outage begins (the gateway answers it with 503)."""


@contextlib.contextmanager
def store_errors() -> Iterator[None]:
    try:
        yield
    except (OSError, HadoopError) as error:
        raise RequestError(f"{STORE_UNAVAILABLE}: {error}") from None


@dataclass
class MapDefaults:
    """FastSLAM settings a build_map request leaves at zero or empty."""

    particles: int = 30
    mode: str = "rbpf"
    passes: int = 1
    tasks: int = 1
    seed: int = 0
    resolution: float = SlamConfig.resolution
    odometry_noise: tuple[float, float, float, float] = SlamConfig.alphas
    """The motion model's alpha1..alpha4 (Probabilistic Robotics Table 5.6) for the robots."""


@dataclass
class ServerConfig:
    state_dir: Path
    robots: list[str]
    default_map: str = "building"
    max_concurrent_jobs: int = 1
    backend: str = "local"
    backend_options: dict[str, Any] = field(default_factory=dict)
    """Passed to the backend (hadoop: ``state_dir`` of the cluster, default `davinci hadoop`'s)."""
    defaults: MapDefaults = field(default_factory=MapDefaults)
    rebuild_after_s: float = 0.0
    """Periodic rebuilds: a map is rebuilt when new bags of its robots arrived and this many
    seconds passed since its last build (0 = only on request)."""
    limits: Limits = field(default_factory=Limits)
    """What one request or job may ask for (davinci.server.limits)."""
    rebuild_maps: dict[str, list[str]] = field(default_factory=dict)
    """Which maps the periodic trigger rebuilds, from which robots (default: the default map from
    every configured robot)."""


MapBuilder = Callable[
    [list[ScanStream], dict[str, Any], Backend, Path, Callable[[float, str], None], Any], None
]
"""Builds the map files of ``davinci map`` into a directory: (one stream per robot, settings,
backend, outdir, progress, the OccupancyMap they refine or None)."""


class DavinciServer:
    def __init__(
        self,
        config: ServerConfig,
        store,
        build_map_files: MapBuilder,
        *,
        on_job: Callable[[Job], None] = lambda job: None,
        on_map: Callable[[MapVersion], None] = lambda version: None,
    ) -> None:
        self.config = config
        for robot in config.robots:
            validate_name("robot", robot)
        self.store = store
        self._build_map_files = build_map_files
        self._on_map = on_map
        state_dir = Path(config.state_dir)
        state_dir.mkdir(parents=True, exist_ok=True)
        # A job's scratch space, owned by this server alone: what a killed one left goes now,
        # before the queue re-runs its unfinished jobs.
        self.work_dir = state_dir / "job-work"
        shutil.rmtree(self.work_dir, ignore_errors=True)
        self.work_dir.mkdir()
        self.maps = MapRegistry(state_dir / "maps", mirror=store)
        self.localizer = Localizer(self.maps)
        self.jobs = JobQueue(
            self._run_job,
            state_dir / "jobs.json",
            max_concurrent=config.max_concurrent_jobs,
            on_change=on_job,
        )
        self._rebuild_lock = threading.Lock()
        self._last_build: dict[str, float] = {}

    # ---- requests ----------------------------------------------------------------------------

    def build_map(
        self,
        *,
        robots: Sequence[str] = (),
        bag_ids: Sequence[str] = (),
        start: float = 0.0,
        end: float = 0.0,
        map_name: str = "",
        particles: int = 0,
        mode: str = "",
        passes: int = 0,
        tasks: int = 0,
        seed: int | None = None,
        base_map: str = "",
    ) -> Job:
        """Queue a map-building job; zero/empty fields take the server's defaults.

        Bags of several robots make a team build (one map in one frame); ``base_map`` (``NAME``
        for its latest version or ``NAME@VERSION``) is a served version the bags refine, and the
        map it is a new version of unless ``map_name`` says otherwise.
        """
        self._check_limits(check_build_request, robots, bag_ids, particles, passes, tasks)
        base = self.version_of(base_map) if base_map else None
        map_name = map_name or (base.name if base is not None else self.config.default_map)
        self._check_name("map", map_name)
        robots = list(robots) or ([] if bag_ids else list(self.config.robots))
        for robot in robots:
            self._check_robot(robot)
        defaults = self.config.defaults
        settings = {
            "particles": particles or defaults.particles,
            "mode": mode or defaults.mode,
            "passes": passes or defaults.passes,
            "tasks": tasks or defaults.tasks,
            "seed": defaults.seed if seed is None else seed,
            "resolution": defaults.resolution,
            "alphas": list(defaults.odometry_noise),
        }
        if settings["mode"] not in ("rbpf", "faithful"):
            raise RequestError(f"unknown mode {settings['mode']!r}: use rbpf or faithful")
        request = {
            "robots": robots,
            "bag_ids": list(bag_ids),
            "start": start,
            "end": end,
            "settings": settings,
            "base_map": None if base is None else {"name": base.name, "version": base.version},
        }
        records = self._select_bags(request)
        self._check_limits(check_selected_bags, len(records))
        request["bag_ids"] = [record.bag_id for record in records]
        request["robots"] = sorted({record.robot for record in records})
        if len(request["robots"]) > 1 and settings["mode"] == "faithful":
            raise RequestError(
                "a team build (bags of several robots) runs in rbpf mode, not faithful"
            )
        self._last_build[map_name] = time.time()
        return self.jobs.submit(map_name, request)

    def version_of(self, map_ref: str) -> MapVersion:
        """The served version ``NAME`` (its latest) or ``NAME@VERSION`` names."""
        try:
            name, number = parse_map_ref(map_ref)
        except ValueError as error:
            raise RequestError(str(error)) from None
        return self.map_version(name, number)

    def job_status(self, job_id: str) -> Job:
        job = self.jobs.get(job_id)
        if job is None:
            raise RequestError(f"unknown job id {job_id!r}")
        return job

    def list_jobs(self) -> list[Job]:
        """Every job the server has (its jobs.json, earlier runs' too), oldest first."""
        return self.jobs.jobs()

    def map_trajectory(self, map_name: str, version: int = 0) -> tuple[MapVersion, np.ndarray]:
        """The (N, 4) ``timestamp x y theta`` path a map version was built along; (0, 4) when
        that version has none (maps built before trajectories were kept)."""
        found = self.map_version(map_name, version)
        path = self.maps.directory(found) / "trajectory.txt"
        return found, read_trajectory(path) if path.is_file() else np.zeros((0, 4))

    def map_section(
        self,
        map_name: str,
        version: int = 0,
        x: float = 0,
        y: float = 0,
        width: float = 0,
        height: float = 0,
    ) -> tuple[MapVersion, OccupancyMap]:
        """A map version cropped to a region in metres (width or height 0: the whole map)."""
        found = self.map_version(map_name, version)
        occ_map = self.maps.load(found)
        if width == 0 or height == 0:
            return found, occ_map
        if not all(math.isfinite(value) for value in (x, y, width, height)):
            raise RequestError("the region must be finite numbers")
        try:
            return found, occ_map.crop(x, y, width, height)
        except ValueError as error:
            raise RequestError(str(error)) from None

    def map_version(self, map_name: str, version: int = 0) -> MapVersion:
        map_name = map_name or self.config.default_map
        self._check_name("map", map_name)
        try:
            return self.maps.get(map_name, version)
        except KeyError as error:
            raise RequestError(error.args[0]) from None

    def localize(
        self,
        map_ref: str,
        ranges: Sequence[float],
        angles: Sequence[float],
        max_range: float,
        laser_offset: tuple[float, float, float] = (0.0, 0.0, 0.0),
        hint: Hint | None = None,
    ) -> tuple[MapVersion, Match | Refusal]:
        """Where a scan fits map ``map_ref`` (NAME or NAME@VERSION; empty: the default map):
        the version matched and the match, or a Refusal when the scan does not say where it is."""
        version = self.version_of(map_ref)
        try:
            match = self.localizer.localize(version, ranges, angles, max_range, laser_offset, hint)
        except LocalizationError as error:
            raise RequestError(str(error)) from None
        return version, match

    def list_maps(self, map_name: str = "") -> list[MapVersion]:
        if map_name:
            self._check_name("map", map_name)
        return self.maps.versions(map_name or None)

    def list_bags(self, robot: str = "", start: float = 0.0, end: float = 0.0) -> list:
        with store_errors():
            if robot:
                self._check_robot(robot)
            return self.store.list(robot=robot or None, start=start or None, end=end or None)

    # ---- periodic rebuilds -------------------------------------------------------------------

    def rebuild_due(self, now: float | None = None) -> list[Job]:
        """Queue a rebuild of every configured map whose robots sent new bags since its last
        build, once ``rebuild_after_s`` has passed; returns the queued jobs."""
        if self.config.rebuild_after_s <= 0:
            return []
        now = time.time() if now is None else now
        maps = self.config.rebuild_maps or {self.config.default_map: list(self.config.robots)}
        queued = []
        with self._rebuild_lock:
            for map_name, robots in maps.items():
                last = self._last_build.get(map_name, self._last_version_time(map_name))
                if now - last < self.config.rebuild_after_s:
                    continue
                for robot in robots:
                    if any(record.uploaded > last for record in self.store.list(robot=robot)):
                        queued.append(self.build_map(robots=[robot], map_name=map_name))
        return queued

    def _last_version_time(self, map_name: str) -> float:
        versions = self.maps.versions(map_name) if (self.maps.root / map_name).is_dir() else []
        return versions[-1].created if versions else 0.0

    # ---- the job itself ----------------------------------------------------------------------

    def _select_bags(self, request: dict[str, Any]) -> list:
        with store_errors():  # a store that does not answer must not look like "no bags"
            return self._find_bags(request)

    def _find_bags(self, request: dict[str, Any]) -> list:
        if request["bag_ids"]:
            records = []
            for bag_id in request["bag_ids"]:
                record = self.store.get(bag_id)
                if record is None:
                    raise RequestError(f"unknown bag id {bag_id!r}")
                records.append(record)
        else:
            records = []
            for robot in request["robots"]:
                records += self.store.list(
                    robot=robot, start=request["start"] or None, end=request["end"] or None
                )
        if not records:
            span = ""
            if request["start"] or request["end"]:
                span = f" between {request['start']} and {request['end'] or 'now'}"
            robots = ", ".join(request["robots"]) or "the named robots"
            raise RequestError(f"no bags of {robots}{span} in the store: nothing to build from")
        return sorted(records, key=lambda record: record.start)

    def _run_job(self, job: Job, progress: Callable[[float, str], None]) -> int:
        records = self._select_bags(job.request)
        limits = self.config.limits
        check_selected_bags(limits, len(records))
        base_request = job.request.get("base_map")
        base = None
        if base_request is not None:
            base = self.map_version(base_request["name"], base_request["version"])
        progress(0.0, f"reading {len(records)} bag(s)")
        with tempfile.TemporaryDirectory(prefix=f"{job.job_id}-", dir=self.work_dir) as tmp:
            by_robot: dict[str, list[ScanStream]] = {}
            for record in records:
                local = self.store.fetch(record.bag_id, Path(tmp) / f"{record.bag_id}.bag")
                try:
                    stream = open_scan_stream(local, robot=record.robot)
                    check_usable(stream, limits.max_odometry_jump_m)
                except DataError as error:  # named by its id, not by the scratch copy's path
                    raise RequestError(f"bag {record.bag_id}: {error.problem}") from None
                by_robot.setdefault(record.robot, []).append(stream)
            streams = [concatenate_streams(by_robot[robot]) for robot in sorted(by_robot)]
            for stream in streams:
                check_map_extent(
                    limits,
                    stream.odom_poses()[:, :2],
                    stream.max_range,
                    job.request["settings"]["resolution"],
                )
            outdir = Path(tmp) / "map"
            backend = get_backend(self.config.backend, **self.config.backend_options)
            base_map = self.maps.load(base) if base is not None else None
            self._build_map_files(
                streams, job.request["settings"], backend, outdir, progress, base_map
            )
            version = self.maps.publish(
                job.map_name,
                outdir,
                job.job_id,
                sorted(by_robot),
                base=base,
                bag_ids=[record.bag_id for record in records],
            )
        self._on_map(version)
        return version.version

    def shutdown(self) -> None:
        self.jobs.shutdown()

    # ---- validation --------------------------------------------------------------------------

    def _check_limits(self, check: Callable[..., None], *args: Any) -> None:
        try:
            check(self.config.limits, *args)
        except LimitExceeded as error:
            raise RequestError(str(error)) from None

    def _check_name(self, kind: str, name: str) -> None:
        try:
            validate_name(kind, name)
        except ValueError as error:
            raise RequestError(str(error)) from None

    def _check_robot(self, robot: str) -> None:
        self._check_name("robot", robot)
        if robot in self.config.robots:
            return
        with store_errors():
            known = bool(self.store.list(robot=robot))
        if not known:
            raise RequestError(
                f"unknown robot {robot!r} (robots: {', '.join(self.config.robots) or 'none'})"
            )
