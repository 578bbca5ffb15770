"""The REST API's Tornado handlers: HTTP in and out, everything else in the protocol modules.

Every handler authenticates in ``prepare`` (401 without a valid token, 403 without the scope,
429 beyond the holder's rate), runs blocking work (ROS calls, the store, map encoding) on the
shared worker pool, and answers errors as ``{"error": "..."}`` with a 4xx/5xx status.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Collection
from dataclasses import asdict
from typing import Any, TypeVar

import tornado.web
from nav_msgs.msg import OccupancyGrid
from tornado.ioloop import IOLoop

from davinci.gateway import plan_requests
from davinci.gateway.auth import Unauthenticated, authenticate, redact
from davinci.gateway.context import GatewayContext
from davinci.gateway.json_body import parse_json
from davinci.gateway.map_formats import CONTENT_TYPES, encode_map
from davinci.gateway.message_conversion import (
    ConversionError,
    binary_to_message,
    json_to_message,
    message_to_binary,
    message_to_json,
)
from davinci.gateway.ros_bridge import (
    NOT_LOCALIZED_MESSAGE,
    RosTimeout,
    RosUnavailable,
    ServerRefused,
)
from davinci.gateway.tokens import READ, WRITE, Principal
from davinci.gateway.uploads import InvalidBag, SpooledUpload, UploadTooLarge, commit_bag
from davinci.hadoop.errors import HadoopError
from davinci.names import validate_name
from davinci.ros.convert import path_trajectory
from davinci.server.limits import LimitExceeded, check_build_request, check_region
from davinci.store.bag_store import BagOfAnotherRobot

ROS_BINARY = "application/x-ros-binary"
UINT32_RANGE = (0, 2**32 - 1)
ROS_TIME_RANGE = (0.0, float(2**32 - 1))
"""Seconds a ROS time can hold (uint32 secs): the range of bag and job stamps."""
REGION_BOUNDS = (-1e6, 1e6)
"""Metres a region's corner and size may reach (1000 km: beyond any building)."""
CELL_INSET = 1e-6
"""Fraction of a cell a snapped region is shrunk by when the server is asked for it."""
Result = TypeVar("Result")


class ApiError(tornado.web.HTTPError):
    """An answer other than success; ``message`` is shown to the client."""

    def __init__(self, status: int, message: str, headers: dict[str, str] | None = None) -> None:
        super().__init__(status, log_message=message.replace("%", "%%"))
        self.message = message
        self.headers = headers or {}


def refusal(error: ServerRefused) -> ApiError:
    """The answer to the server's ``success: false``: 503 when its store is down, 404 when the
    request names something that does not exist, else 400."""
    status = 503 if error.unavailable else 404 if error.not_found else 400
    return ApiError(status, str(error))


class ApiHandler(tornado.web.RequestHandler):
    """Base of every authenticated handler."""

    principal: Principal

    def initialize(self, context: GatewayContext) -> None:
        self.context = context

    def prepare(self) -> None:
        try:
            self.principal = authenticate(self.request, self.context.tokens)
        except Unauthenticated as error:
            raise ApiError(
                401, str(error), {"WWW-Authenticate": 'Bearer realm="davinci"'}
            ) from None
        needed = self.required_scope()
        if needed not in self.principal.scopes:
            raise ApiError(403, f"token {self.principal.name!r} lacks the {needed} scope")
        wait = self.context.limiter.allow(self.principal.name)
        if wait:
            raise ApiError(
                429,
                f"rate limit of {self.context.config.rate:g} requests/s exceeded",
                {"Retry-After": str(math.ceil(wait))},
            )

    def _request_summary(self) -> str:  # tornado's error log lines: never with a token
        return f"{self.request.method} {redact(self.request.uri)} ({self.request.remote_ip})"

    def required_scope(self) -> str:
        return READ if self.request.method in ("GET", "HEAD") else WRITE

    def write_error(self, status_code: int, **kwargs: Any) -> None:
        error = kwargs.get("exc_info", (None, None, None))[1]
        message = self._reason
        if isinstance(error, ApiError):
            message = error.message
            for name, value in error.headers.items():
                self.set_header(name, value)
        self.set_header("Content-Type", "application/json")
        self.finish(json.dumps({"error": message, "status": status_code}))

    def write_json(self, value: Any, status: int = 200) -> None:
        self.set_status(status)
        self.set_header("Content-Type", "application/json")
        self.finish(json.dumps(value))

    async def blocking(self, function: Callable[..., Result], *args: Any, **kwargs: Any) -> Result:
        """Run ``function`` on the worker pool; the failures it may raise become 4xx/5xx."""
        try:
            return await IOLoop.current().run_in_executor(
                self.context.executor, lambda: function(*args, **kwargs)
            )
        except ServerRefused as error:
            raise refusal(error) from None
        except ConversionError as error:
            raise ApiError(400, str(error)) from None
        except RosTimeout as error:
            raise ApiError(504, str(error)) from None
        except RosUnavailable as error:
            raise ApiError(503, str(error)) from None
        except LimitExceeded as error:
            raise ApiError(400, str(error)) from None
        except (OSError, HadoopError) as error:  # the store's disk or HDFS
            raise ApiError(503, f"the store is unavailable: {error}") from None

    # ---- request parsing -----------------------------------------------------------------------

    def name_argument(self, kind: str, value: str) -> str:
        try:
            return validate_name(kind, value)
        except ValueError as error:
            raise ApiError(400, str(error)) from None

    def number_argument(
        self,
        name: str,
        default: float,
        *,
        integer: bool = False,
        bounds: tuple[float, float] = (-math.inf, math.inf),
    ) -> Any:
        """A numeric query parameter within ``bounds`` (and finite), else 400 saying why."""
        text = self.get_query_argument(name, None)
        if text is None or text == "":
            return default
        try:
            value = int(text) if integer else float(text)
        except ValueError:
            kind = "a whole number" if integer else "a number"
            raise ApiError(400, f"query parameter {name} must be {kind}, got {text!r}") from None
        low, high = bounds
        if not (math.isfinite(value) and low <= value <= high):
            raise ApiError(400, f"query parameter {name} must be finite, from {low:g} to {high:g}")
        return value

    def json_body(self) -> Any:
        if not self.request.body:
            return {}
        try:
            return parse_json(self.request.body, self.context.config.limits)
        except LimitExceeded as error:
            raise ApiError(400, str(error)) from None
        except (ValueError, UnicodeDecodeError) as error:
            raise ApiError(400, f"the request body is not JSON: {error}") from None

    def request_message(self, message_class: type) -> Any:
        """The body as a ``message_class``: ROS binary when its Content-Type says so, else
        rosbridge JSON (an empty body keeps every field's default)."""
        try:
            if self.request.headers.get("Content-Type", "").startswith(ROS_BINARY):
                return binary_to_message(message_class, self.request.body)
            return json_to_message(message_class, self.json_body(), "request")
        except ConversionError as error:
            raise ApiError(400, str(error)) from None
        except (TypeError, ValueError) as error:  # e.g. genpy refusing a negative time
            raise ApiError(
                400, f"the request does not fit {message_class._type}: {error}"
            ) from None

    def wants_ros_binary(self) -> bool:
        return ROS_BINARY in self.request.headers.get("Accept", "")

    def write_message(self, message: Any, status: int = 200) -> None:
        """A ROS message as rosbridge JSON, or its binary form when the client asks for it."""
        if not self.wants_ros_binary():
            self.write_json(self.message_json(message), status)
            return
        self.set_status(status)
        self.set_ros_headers(message)
        self.finish(message_to_binary(message))

    def message_json(self, message: Any) -> dict[str, Any]:
        """rosbridge JSON of a message (non-finite floats as null, or as strings when the
        gateway's ~lossless_floats is set)."""
        return message_to_json(message, self.context.config.lossless_floats)

    def set_ros_headers(self, message: Any) -> None:
        self.set_header("Content-Type", ROS_BINARY)
        self.set_header("X-ROS-Type", message._type)
        self.set_header("X-ROS-MD5", message._md5sum)

    def check_robot(self, robot: str) -> None:
        if not self.principal.may_act_for(robot):
            raise ApiError(403, f"token {self.principal.name!r} may not act for robot {robot!r}")

    async def check_map_write(self, map_name: str) -> None:
        """403 unless this token may publish a version of ``map_name`` (tokens.py: owners)."""
        name = map_name or self.context.config.default_map
        listed = await self.blocking(self.context.bridge.call_server, "list_maps", map_name=name)
        owners = {robot for info in listed.maps for robot in info.robots}
        if not self.principal.may_write_map(name, owners):
            raise ApiError(
                403,
                f"token {self.principal.name!r} may not publish map {name!r}, built from "
                f"{', '.join(sorted(owners))}: it needs the maps:{name} scope",
            )


class NotFoundHandler(ApiHandler):
    """Any other path: 401 without a token (nothing is revealed), else a JSON 404."""

    def prepare(self) -> None:
        super().prepare()
        raise ApiError(404, f"no such resource: {self.request.path}")


class HealthHandler(tornado.web.RequestHandler):
    def get(self) -> None:
        self.set_header("Content-Type", "application/json")
        self.finish(json.dumps({"status": "ok"}))


class OpenApiHandler(ApiHandler):
    def initialize(self, context: GatewayContext, document: dict) -> None:
        super().initialize(context)
        self.document = document

    def get(self) -> None:
        self.write_json(self.document)


# ---- bags --------------------------------------------------------------------------------------


def bag_json(record: Any) -> dict[str, Any]:
    return asdict(record)


@tornado.web.stream_request_body
class BagsHandler(ApiHandler):
    """``GET /api/v1/bags`` lists; ``POST /api/v1/bags?robot=NAME[&build=1&map=NAME]`` uploads
    the body, spooled to disk as it arrives (never held whole in memory)."""

    upload: SpooledUpload | None = None
    too_large = False

    def prepare(self) -> None:
        super().prepare()
        if self.request.method != "POST":
            return
        robot = self.name_argument("robot", self.get_query_argument("robot", ""))
        self.check_robot(robot)
        limit = self.context.config.max_upload_bytes
        # A body somewhat over the limit is read and dropped, so the client gets to read the 413
        # (most stop reading answers until they have sent their body); far over it, the 413 is
        # sent at once and the connection closed rather than read to the end. The handler
        # counts a chunked body itself: tornado's own body limit would answer a bare 400.
        self.drain_limit = 2 * limit + 2**20
        length = self.request.headers.get("Content-Length", "")
        if length.isdigit() and int(length) > self.drain_limit:
            raise ApiError(413, f"the bag is {length} bytes; uploads are limited to {limit}")
        self.request.connection.set_max_body_size(2**62)
        self.received = 0
        self.upload = SpooledUpload(self.context.spool_dir, limit)
        self.last_data = time.monotonic()
        self.watch_idle()

    def watch_idle(self) -> None:
        """Drop the upload (and close the connection) once it has sent nothing for
        ``upload_idle_timeout_s``: a stalled client must not hold a spool file and a socket."""
        if self.upload is None:
            return
        timeout = self.context.config.upload_idle_timeout_s
        idle = time.monotonic() - self.last_data
        if idle < timeout:
            IOLoop.current().call_later(timeout - idle, self.watch_idle)
            return
        self.upload.discard()
        self.upload = None
        self.request.connection.close()

    def data_received(self, chunk: bytes) -> None:
        if self.request.method != "POST":
            return  # not an upload: answered 405, its body (within max_request_bytes) dropped
        self.last_data = time.monotonic()
        self.received += len(chunk)
        if self.received > self.drain_limit and not self._finished:
            limit = self.context.config.max_upload_bytes
            error = ApiError(413, f"the bag is over {self.received} bytes; the limit is {limit}")
            self.send_error(413, exc_info=(ApiError, error, None))
        if self.upload is None:
            return
        try:
            self.upload.write(chunk)
        except UploadTooLarge:
            self.upload.discard()
            self.upload = None
            self.too_large = True

    async def get(self) -> None:
        robot = self.get_query_argument("robot", "")
        if robot:
            self.name_argument("robot", robot)
        start = self.number_argument("start", 0.0, bounds=ROS_TIME_RANGE) or None
        end = self.number_argument("end", 0.0, bounds=ROS_TIME_RANGE) or None
        records = await self.blocking(
            self.context.store.list, robot=robot or None, start=start, end=end
        )
        self.write_json(
            {"bags": [bag_json(r) for r in records if self.principal.may_act_for(r.robot)]}
        )

    async def post(self) -> None:
        limit = self.context.config.max_upload_bytes
        if self.too_large or self.upload is None:
            raise ApiError(413, f"the bag is too large: uploads are limited to {limit} bytes")
        robot = self.get_query_argument("robot")
        build = self.get_query_argument("build", "0") in ("1", "true", "yes")
        map_name = self.get_query_argument("map", "")
        if map_name:
            self.name_argument("map", map_name)
        if build:
            await self.check_map_write(map_name)
        upload, self.upload = self.upload, None
        try:
            record, created = await self.blocking(
                commit_bag,
                self.context.store,
                robot,
                upload,
                self.principal.name,
                self.context.config.limits.max_odometry_jump_m,
            )
        except InvalidBag as error:
            raise ApiError(400, str(error)) from None
        except BagOfAnotherRobot as error:
            raise ApiError(409, f"{error.problem}: upload it with that robot's token") from None
        answer: dict[str, Any] = {"bag": bag_json(record), "created": created}
        if build:
            response = await self.blocking(
                self.context.bridge.call_server, "build_map", robots=[robot], map_name=map_name
            )
            answer["job_id"] = response.job_id
        self.write_json(answer, 201 if created else 200)

    def on_finish(self) -> None:
        if self.upload is not None:  # the request ended before post() took the upload
            self.upload.discard()
            self.upload = None

    def on_connection_close(self) -> None:
        self.on_finish()
        super().on_connection_close()  # ends the wait for the rest of the body


class BagHandler(ApiHandler):
    async def get(self, bag_id: str) -> None:
        record = await self.blocking(self.context.store.get, bag_id)
        if record is None or not self.principal.may_act_for(record.robot):
            raise ApiError(404, f"no bag with id {bag_id!r}")
        self.write_json(bag_json(record))


class RobotsHandler(ApiHandler):
    async def get(self) -> None:
        records = await self.blocking(self.context.store.list)
        robots: dict[str, dict[str, Any]] = {}
        for record in records:
            if self.principal.may_act_for(record.robot):
                entry = robots.setdefault(record.robot, {"name": record.robot, "bags": 0})
                entry["bags"] += 1
                entry["last_bag_end"] = record.end
        self.write_json({"robots": list(robots.values())})


# ---- maps and jobs -----------------------------------------------------------------------------


class MapsHandler(ApiHandler):
    async def get(self) -> None:
        name = self.get_query_argument("name", "")
        if name:
            self.name_argument("map", name)
        response = await self.blocking(self.context.bridge.call_server, "list_maps", map_name=name)
        self.write_json({"maps": [self.message_json(info) for info in response.maps]})


class MapHandler(ApiHandler):
    """``GET /api/v1/maps/{name}[.png|.zip]?version=&x=&y=&w=&h=``."""

    async def get(self, name: str, suffix: str | None) -> None:
        name = self.name_argument("map", name)
        version = self.number_argument("version", 0, integer=True, bounds=UINT32_RANGE)
        region = tuple(
            self.number_argument(key, 0.0, bounds=REGION_BOUNDS) for key in ("x", "y", "w", "h")
        )
        form = suffix or ("ros" if self.wants_ros_binary() else "json")
        bridge = self.context.bridge
        listed = await self.blocking(bridge.call_server, "list_maps", map_name=name)
        versions = [info.version for info in listed.maps]
        if not versions:
            raise ApiError(404, f"no map named {name!r}")
        if version and version not in versions:
            raise ApiError(
                404, f"map {name!r} has no version {version} (latest is {max(versions)})"
            )
        version = version or max(versions)
        info = next(info for info in listed.maps if info.version == version)
        region = snap_region(region, info)
        if region[2] and region[3]:
            try:
                check_region(self.context.config.limits, region[2], region[3], info.resolution)
            except LimitExceeded as error:
                raise ApiError(400, str(error)) from None

        # Asked for just inside the cells' borders, so that float error never adds a neighbour.
        inset = CELL_INSET * info.resolution if region[2] and region[3] else 0.0

        def make() -> bytes:
            grid = bridge.call_server(
                "get_map_section",
                map_name=name,
                version=version,
                x=region[0] + inset,
                y=region[1] + inset,
                width=region[2] - 2 * inset,
                height=region[3] - 2 * inset,
            ).map
            trajectory = None
            if form == "png":
                path = bridge.call_server("get_map_trajectory", map_name=name, version=version).path
                trajectory = path_trajectory(path) if path.poses else None
            return encode_map(grid, form, trajectory)

        body = await self.blocking(
            self.context.cache.get_or_make, (name, version, region, form), make
        )
        self.set_header("Content-Type", CONTENT_TYPES[form])
        self.set_header("X-Map-Version", str(version))
        self.set_header("X-Map-Region", ",".join(f"{value:.9g}" for value in region))
        if form == "ros":
            self.set_header("X-ROS-Type", OccupancyGrid._type)
            self.set_header("X-ROS-MD5", OccupancyGrid._md5sum)
        if form == "zip":
            self.set_header("Content-Disposition", f'attachment; filename="{name}-{version}.zip"')
        self.finish(body)


def snap_region(
    region: tuple[float, float, float, float], info: Any
) -> tuple[float, float, float, float]:
    """(x, y, w, h) in metres as the whole cells of map ``info`` (a MapInfo) it covers, clipped
    to the map: the same cells are one cache entry however the client spells the corners
    (w=5000.000001 and w=5000 ask for one section). A region that misses the map, or has no
    positive size, is passed on as it is for the server to refuse."""
    x, y, width, height = region
    if not (width and height):
        return (0.0, 0.0, 0.0, 0.0)  # the whole map
    resolution, origin = info.resolution, info.origin.position
    col0 = max(math.floor(round((x - origin.x) / resolution, 6)), 0)
    row0 = max(math.floor(round((y - origin.y) / resolution, 6)), 0)
    col1 = min(math.ceil(round((x + width - origin.x) / resolution, 6)), info.width)
    row1 = min(math.ceil(round((y + height - origin.y) / resolution, 6)), info.height)
    if width < 0 or height < 0 or col0 >= col1 or row0 >= row1:
        return region
    return (
        round(origin.x + col0 * resolution, 9),
        round(origin.y + row0 * resolution, 9),
        round((col1 - col0) * resolution, 9),
        round((row1 - row0) * resolution, 9),
    )


@tornado.web.stream_request_body
class MessageBodyHandler(ApiHandler):
    """A handler whose body is one ROS message (JSON or binary), at most ``max_request_bytes``.

    Streamed, so that a larger body gets a 413 naming the limit instead of the connection being
    closed by the server's own body limit; the body is read into memory (it is small).
    """

    too_large = False

    def prepare(self) -> None:
        super().prepare()
        self._body = bytearray()
        limit = self.context.config.max_request_bytes
        length = self.request.headers.get("Content-Length", "")
        if length.isdigit() and int(length) > limit:
            raise ApiError(413, f"the request body is {length} bytes; the limit is {limit}")
        self.request.connection.set_max_body_size(2 * limit + 2**20)  # read on, then 413

    def data_received(self, chunk: bytes) -> None:
        if len(self._body) + len(chunk) > self.context.config.max_request_bytes:
            self.too_large = True
        elif not self.too_large:
            self._body += chunk

    def complete_body(self) -> None:
        """Make the streamed body the request's body (call first in the method)."""
        if self.too_large:
            limit = self.context.config.max_request_bytes
            raise ApiError(413, f"the request body is over the limit of {limit} bytes")
        self.request.body = bytes(self._body)


class MapBuildHandler(MessageBodyHandler):
    """``POST /api/v1/maps/{name}/build`` with a JSON body of davinci/BuildMap request fields."""

    async def post(self, name: str) -> None:
        self.complete_body()
        name = self.name_argument("map", name)
        bridge = self.context.bridge
        service = "/davinci/build_map"
        service_class = await self.blocking(bridge.service_class, service)
        request = self.request_message(service_class._request_class)
        if request.map_name not in ("", name):
            raise ApiError(400, "the map name is in the path; leave map_name out of the body")
        request.map_name = name
        try:
            check_build_request(
                self.context.config.limits,
                request.robots,
                request.bag_ids,
                request.particles,
                request.passes,
                request.tasks,
            )
        except LimitExceeded as error:
            raise ApiError(400, str(error)) from None
        await self.check_build_scope(request)
        await self.check_map_write(name)
        response = await self.blocking(bridge.call, service, request)
        if not response.success:  # a build naming what is missing is a bad request: 400
            unavailable = ServerRefused(response.message).unavailable
            raise ApiError(503 if unavailable else 400, response.message)
        self.write_json(
            {"job_id": response.job_id, "status": f"/api/v1/jobs/{response.job_id}"}, 202
        )

    async def check_build_scope(self, request: Any) -> None:
        if self.principal.all_robots:
            return
        if not request.robots and not request.bag_ids:
            request.robots = sorted(self.principal.robots)
        for robot in request.robots:
            self.name_argument("robot", robot)
            self.check_robot(robot)
        for bag_id in request.bag_ids:
            record = await self.blocking(self.context.store.get, bag_id)
            if record is None or not self.principal.may_act_for(record.robot):
                raise ApiError(404, f"no bag with id {bag_id!r}")


class MapLocalizeHandler(MessageBodyHandler):
    """``POST /api/v1/maps/{name}/localize[?version=N]`` with a davinci/Localize request (JSON or
    ROS binary; the map comes from the path): the robot's pose on the map. Read scope: it changes
    nothing. 422 when the scan does not say where the robot is."""

    def required_scope(self) -> str:
        return READ

    async def post(self, name: str) -> None:
        self.complete_body()
        name = self.name_argument("map", name)
        version = self.number_argument("version", 0, integer=True, bounds=UINT32_RANGE)
        bridge = self.context.bridge
        service = "/davinci/localize"
        service_class = await self.blocking(bridge.service_class, service)
        request = self.request_message(service_class._request_class)
        if request.map:
            raise ApiError(400, "the map name is in the path; leave map out of the body")
        request.map = f"{name}@{version}" if version else name
        response = await self.blocking(bridge.call, service, request)
        if not response.success:
            refused = ServerRefused(response.message)
            if response.message.startswith(NOT_LOCALIZED_MESSAGE):
                raise ApiError(422, response.message)
            raise ApiError(404 if refused.not_found else 400, response.message)
        self.write_message(response)


class MapPlanHandler(MessageBodyHandler):
    """``POST /api/v1/maps/{name}/plan``: one global plan, or a batch for a team (JSON, see
    davinci.gateway.plan_requests). Planning changes nothing: the read scope suffices, and a
    token restricted to some robots may plan only for them."""

    def required_scope(self) -> str:
        return READ

    async def post(self, name: str) -> None:
        self.complete_body()
        name = self.name_argument("map", name)
        body = self.json_body()
        batch = plan_requests.is_batch(body)
        try:
            fields = (plan_requests.batch_request if batch else plan_requests.single_request)(
                body, name
            )
        except plan_requests.PlanRequestError as error:
            raise ApiError(400, str(error)) from None
        for robot in fields.get("robots", [fields.get("robot", "")]):
            if robot:
                self.check_robot(robot)
        service = "/davinci/make_plans" if batch else "/davinci/make_plan"
        bridge = self.context.bridge
        service_class = await self.blocking(bridge.service_class, service)
        response = await self.blocking(bridge.call, service, service_class._request_class(**fields))
        if not response.success:
            reason = getattr(response, "reason", "bad_request")
            status = plan_requests.STATUS_OF_REASON.get(reason, 422)
            self.write_json({"error": response.message, "status": status, "reason": reason}, status)
            return
        answer = plan_requests.batch_answer if batch else plan_requests.single_answer
        self.write_json(answer(response, name))


class JobsHandler(ApiHandler):
    async def get(self) -> None:
        response = await self.blocking(self.context.bridge.call_server, "list_jobs")
        self.write_json({"jobs": [self.message_json(status) for status in response.jobs]})


class JobHandler(ApiHandler):
    async def get(self, job_id: str) -> None:
        response = await self.blocking(self.context.bridge.call_server, "job_status", job_id=job_id)
        self.write_json(self.message_json(response.status))


# ---- ROS services and topics, generically -------------------------------------------------------


def offered(kind: str, name: str, allowed: Collection[str]) -> str:
    """``name`` if it is on the allow-list, else 404 listing what is offered."""
    if name not in allowed:
        raise ApiError(
            404, f"{kind} {name} is not offered over HTTP (offered: {', '.join(allowed)})"
        )
    return name


class ServiceHandler(MessageBodyHandler):
    """``POST /api/v1/services/{service}``: an allow-listed ROS service, request and response as
    rosbridge JSON or ROS binary (``Content-Type``/``Accept: application/x-ros-binary``). The
    allow-list says which scope each service needs."""

    def required_scope(self) -> str:
        return self.context.config.services.get("/" + self.path_args[0], WRITE)

    async def post(self, path: str) -> None:
        self.complete_body()
        service = offered("service", "/" + path, self.context.config.services)
        if self.context.config.services[service] == WRITE and not self.principal.all_robots:
            # A generic request cannot be checked against robots: only unrestricted tokens.
            raise ApiError(403, f"{service} needs a token valid for every robot")
        service_class = await self.blocking(self.context.bridge.service_class, service)
        request = self.request_message(service_class._request_class)
        robot = getattr(request, "robot", "")
        if robot:
            self.check_robot(robot)
        response = await self.blocking(self.context.bridge.call, service, request)
        if hasattr(response, "bags"):  # list_bags: only the bags of the token's robots
            response.bags = [bag for bag in response.bags if self.principal.may_act_for(bag.robot)]
        self.write_message(response)


class TopicHandler(ApiHandler):
    """``GET /api/v1/topics/{topic}``: the latest message of an allow-listed latched topic."""

    async def get(self, path: str) -> None:
        topic = offered("topic", "/" + path, self.context.config.topics)
        message = await self.blocking(self.context.bridge.latest_message, topic)
        if message is None:
            raise ApiError(404, f"no message has been published on {topic} yet")
        self.write_message(message)
