"""The ``davinci_server`` ROS node: the server's services and topics over rospy.

Services: ``/davinci/build_map``, ``/davinci/job_status``, ``/davinci/get_map_section``,
``/davinci/list_maps``, ``/davinci/list_bags``, ``/davinci/list_jobs``,
``/davinci/get_map_trajectory``, ``/davinci/localize`` (a scan's pose on a map) and the standard
``/davinci/static_map``
(nav_msgs/GetMap, so map_server clients work unchanged). Topics: ``/davinci/jobs`` (JobStatus on
every change), latched ``/davinci/map`` and ``/davinci/map_metadata`` (the latest map),
latched ``/davinci/map_updated`` (MapInfo of each new version).
``/davinci/get_map_trajectory``, the standard ``/davinci/static_map`` (nav_msgs/GetMap, so
map_server clients work unchanged), and ``/davinci/make_plan`` / ``/davinci/make_plans`` (global
plans, davinci.server.planning_node). Topics: ``/davinci/jobs`` (JobStatus on every change),
latched ``/davinci/map`` and ``/davinci/map_metadata`` (the latest map), latched
``/davinci/map_updated`` (MapInfo of each new version).

A bad request gets ``success: false`` and a message saying why; the node never dies of one.
"""

from __future__ import annotations

import functools
import threading
from collections.abc import Callable
from pathlib import Path

import rospy
from nav_msgs.msg import MapMetaData, OccupancyGrid
from nav_msgs.srv import GetMap, GetMapResponse

from davinci.msg import JobStatus, MapInfo
from davinci.registration import Refusal
from davinci.ros.convert import (
    bag_info_message,
    job_status_message,
    laser_scan_arrays,
    map_info_message,
    map_metadata,
    occupancy_grid,
    pose_with_covariance,
    trajectory_path,
)
from davinci.ros.params import float_list, open_store_from_params, robot_list
from davinci.server.answers import answers_errors
from davinci.server.building import build_map_files
from davinci.server.core import DavinciServer, MapDefaults, RequestError, ServerConfig
from davinci.server.jobs import Job
from davinci.server.limits import Limits
from davinci.server.localization import Hint
from davinci.server.maps import MapVersion
from davinci.server.planning_node import PlanningServices, planning_config_from_params
from davinci.server.warm_up import warm_up
from davinci.slam.config import SlamConfig
from davinci.srv import (
    BuildMap,
    BuildMapResponse,
    GetJobStatus,
    GetJobStatusResponse,
    GetMapSection,
    GetMapSectionResponse,
    GetMapTrajectory,
    GetMapTrajectoryResponse,
    ListBags,
    ListBagsResponse,
    ListJobs,
    ListJobsResponse,
    ListMaps,
    ListMapsResponse,
    Localize,
    LocalizeResponse,
)

NOT_LOCALIZED = "not localized"
"""How a /davinci/localize answer without a pose begins (the gateway tells it from bad requests)."""


class ServerNode:
    def __init__(self, server_factory: Callable[..., DavinciServer]) -> None:
        self.jobs_topic = rospy.Publisher("/davinci/jobs", JobStatus, queue_size=50)
        self.map_topic = rospy.Publisher("/davinci/map", OccupancyGrid, queue_size=1, latch=True)
        self.metadata_topic = rospy.Publisher(
            "/davinci/map_metadata", MapMetaData, queue_size=1, latch=True
        )
        self.updated_topic = rospy.Publisher(
            "/davinci/map_updated", MapInfo, queue_size=10, latch=True
        )
        self.server = server_factory(on_job=self._job_changed, on_map=self._map_published)
        rospy.Service("/davinci/build_map", BuildMap, self.build_map)
        rospy.Service("/davinci/job_status", GetJobStatus, self.job_status)
        rospy.Service("/davinci/get_map_section", GetMapSection, self.get_map_section)
        rospy.Service("/davinci/list_maps", ListMaps, self.list_maps)
        rospy.Service("/davinci/list_bags", ListBags, self.list_bags)
        rospy.Service("/davinci/list_jobs", ListJobs, self.list_jobs)
        rospy.Service("/davinci/get_map_trajectory", GetMapTrajectory, self.get_map_trajectory)
        rospy.Service("/davinci/static_map", GetMap, self.static_map)
        rospy.Service("/davinci/localize", Localize, self.localize)
        PlanningServices(self.server, planning_config_from_params())
        # Only once the services answer: a node that receives the latched map may ask them for
        # it at once. The warm-up after them too, so that it does not hold up their registration.
        latest = self.server.maps.latest()
        if latest is not None:
            self._publish_map(latest)
        threading.Thread(target=self._warm_up, name="warm-up", daemon=True).start()
        if self.server.config.rebuild_after_s > 0:
            rospy.Timer(rospy.Duration(min(10.0, self.server.config.rebuild_after_s)), self._tick)
        rospy.on_shutdown(self.server.shutdown)
        rospy.loginfo(
            f"davinci_server ready: robots {self.server.config.robots}, "
            f"{len(self.server.maps.versions())} map version(s) loaded"
        )

    def _warm_up(self) -> None:
        """davinci.server.warm_up in the background: the services answer meanwhile."""
        try:
            seconds = warm_up()
        except ValueError as error:  # the kernels ran all the same
            rospy.logwarn(f"warm-up: {error}")
            return
        rospy.loginfo(f"davinci_server: localization and planning kernels ready in {seconds:.1f} s")

    @answers_errors(BuildMapResponse, RequestError)
    def build_map(self, request) -> BuildMapResponse:
        job = self.server.build_map(
            robots=request.robots,
            bag_ids=request.bag_ids,
            start=request.start.to_sec(),
            end=request.end.to_sec(),
            map_name=request.map_name,
            particles=request.particles,
            mode=request.mode,
            passes=request.passes,
            tasks=request.tasks,
            seed=request.seed if request.seed else None,
            base_map=request.base_map,
        )
        rospy.loginfo(f"job {job.job_id}: build map {job.map_name} from {job.request['bag_ids']}")
        return BuildMapResponse(success=True, message=f"queued job {job.job_id}", job_id=job.job_id)

    @answers_errors(GetJobStatusResponse, RequestError)
    def job_status(self, request) -> GetJobStatusResponse:
        job = self.server.job_status(request.job_id)
        return GetJobStatusResponse(
            success=True, message=job.message, status=job_status_message(job)
        )

    @answers_errors(GetMapSectionResponse, RequestError)
    def get_map_section(self, request) -> GetMapSectionResponse:
        version, section = self.server.map_section(
            request.map_name, request.version, request.x, request.y, request.width, request.height
        )
        return GetMapSectionResponse(
            success=True,
            message=f"map {version.name} version {version.version}: "
            f"{section.width}x{section.height} cells",
            map=occupancy_grid(section, version.created),
        )

    @answers_errors(ListMapsResponse, RequestError)
    def list_maps(self, request) -> ListMapsResponse:
        versions = self.server.list_maps(request.map_name)
        return ListMapsResponse(
            success=True,
            message=f"{len(versions)} map version(s)",
            maps=[map_info_message(version) for version in versions],
        )

    @answers_errors(ListBagsResponse, RequestError)
    def list_bags(self, request) -> ListBagsResponse:
        records = self.server.list_bags(request.robot, request.start.to_sec(), request.end.to_sec())
        return ListBagsResponse(
            success=True,
            message=f"{len(records)} bag(s)",
            bags=[bag_info_message(record) for record in records],
        )

    @answers_errors(ListJobsResponse, RequestError)
    def list_jobs(self, request) -> ListJobsResponse:
        jobs = self.server.list_jobs()
        return ListJobsResponse(
            success=True,
            message=f"{len(jobs)} job(s)",
            jobs=[job_status_message(job) for job in jobs],
        )

    @answers_errors(GetMapTrajectoryResponse, RequestError)
    def get_map_trajectory(self, request) -> GetMapTrajectoryResponse:
        version, poses = self.server.map_trajectory(request.map_name, request.version)
        return GetMapTrajectoryResponse(
            success=True,
            message=f"map {version.name} version {version.version}: {len(poses)} pose(s)",
            version=version.version,
            path=trajectory_path(poses),
        )

    @answers_errors(LocalizeResponse, RequestError)
    def localize(self, request) -> LocalizeResponse:
        scan, offset = request.scan, request.laser_offset
        ranges, angles = laser_scan_arrays(scan)
        hint = None
        if request.use_hint:
            hint = Hint(
                request.hint.x,
                request.hint.y,
                request.hint.theta,
                request.linear_window,
                request.angular_window,
            )
        version, match = self.server.localize(
            request.map, ranges, angles, scan.range_max, (offset.x, offset.y, offset.theta), hint
        )
        where = f"map {version.name} version {version.version}"
        if isinstance(match, Refusal):
            searched = "near the hint" if hint else "anywhere"
            response = LocalizeResponse(
                success=False,
                message=f"{NOT_LOCALIZED} on {where} (searched {searched}): {match.reason}",
                map_name=version.name,
                map_version=version.version,
            )
            if match.match is not None:  # the best pose, too uncertain: the caller may judge
                response.pose = pose_with_covariance(
                    match.match.pose, match.match.covariance, scan.header.stamp
                )
                response.score = match.match.score
            return response
        x, y, theta = match.pose
        return LocalizeResponse(
            success=True,
            message=f"localized on {where} at ({x:.3f}, {y:.3f}, {theta:.3f}), "
            f"score {match.score:.3f}",
            pose=pose_with_covariance(match.pose, match.covariance, scan.header.stamp),
            score=match.score,
            map_name=version.name,
            map_version=version.version,
        )

    def static_map(self, request) -> GetMapResponse:
        # nav_msgs/GetMap has no error field: map_server clients treat a failed call as "no map".
        try:
            version, occ_map = self.server.map_section(self.server.config.default_map)
        except RequestError as error:
            raise rospy.ServiceException(str(error)) from None
        return GetMapResponse(map=occupancy_grid(occ_map, version.created))

    def _job_changed(self, job: Job) -> None:
        self.jobs_topic.publish(job_status_message(job))

    def _map_published(self, version: MapVersion) -> None:
        rospy.loginfo(f"map {version.name} version {version.version} published")
        self._publish_map(version)

    def _publish_map(self, version: MapVersion) -> None:
        occ_map = self.server.maps.load(version)
        self.map_topic.publish(occupancy_grid(occ_map, version.created))
        self.metadata_topic.publish(map_metadata(occ_map, version.created))
        self.updated_topic.publish(map_info_message(version))

    def _tick(self, event) -> None:
        for job in self.server.rebuild_due():
            rospy.loginfo(f"periodic rebuild: job {job.job_id} for map {job.map_name}")


def backend_options() -> dict[str, str]:
    """``~hadoop_state_dir``: the cluster the hadoop backend uses (default `davinci hadoop`'s)."""
    state_dir = rospy.get_param("~hadoop_state_dir", "")
    return (
        {"state_dir": state_dir}
        if state_dir and rospy.get_param("~backend", "") == "hadoop"
        else {}
    )


def odometry_noise_param() -> tuple[float, ...]:
    """``~odometry_noise``: the motion model's four variances; empty or unset: the engine's."""
    value = rospy.get_param("~odometry_noise", "")
    if value == "":
        return MapDefaults.odometry_noise
    return float_list(value, 4, "odometry_noise")


def config_from_params() -> ServerConfig:
    """The server's configuration from its private ROS parameters (see launch/server.launch)."""
    defaults = MapDefaults(
        particles=int(rospy.get_param("~particles", 30)),
        mode=rospy.get_param("~mode", "rbpf"),
        passes=int(rospy.get_param("~passes", 1)),
        tasks=int(rospy.get_param("~tasks", 1)),
        seed=int(rospy.get_param("~seed", 0)),
        # "" (launch/server.launch's default): the engine's one default cell size.
        resolution=float(rospy.get_param("~resolution", "") or SlamConfig.resolution),
        odometry_noise=odometry_noise_param(),
    )
    return ServerConfig(
        state_dir=Path(rospy.get_param("~state_dir", str(Path.home() / ".davinci"))),
        robots=robot_list(rospy.get_param("~robots", "robot1")),
        default_map=rospy.get_param("~default_map", "building"),
        max_concurrent_jobs=int(rospy.get_param("~max_concurrent_jobs", 1)),
        backend=rospy.get_param("~backend", "local"),
        backend_options=backend_options(),
        defaults=defaults,
        limits=Limits.from_params(rospy.get_param),
        rebuild_after_s=60.0 * float(rospy.get_param("~rebuild_after_min", 0.0)),
    )


def main() -> int:
    rospy.init_node("davinci_server")
    config = config_from_params()
    store = open_store_from_params(config.state_dir)
    for leftover in store.remove_debris():
        rospy.logwarn(f"davinci_server: removed {leftover}, left by a process that was killed")
    ServerNode(functools.partial(DavinciServer, config, store, build_map_files))
    rospy.spin()
    return 0
