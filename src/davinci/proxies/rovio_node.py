"""``rovio_proxy``: a ROS node standing in for a WowWee Rovio on Wi-Fi.

Three loops, each with its own HTTP requests so a slow camera never delays driving:
- drive: while ``/<robot>/cmd_vel`` is fresh, resend its manual drive command at ~drive_rate (the
  Rovio moves only briefly per command); when it goes stale, send stop once (the watchdog);
- status: GetReport + GetMCUReport at ~report_rate -> ``/<robot>/odom`` (wheel ticks) with
  ``/tf``, ``/<robot>/northstar`` (davinci/RovioNorthStar) and ``/<robot>/battery``;
- camera: ``/Jpeg/CamImg<n>.jpg`` at ~camera_rate -> ``/<robot>/camera/image/compressed``.
An unreachable robot is logged once when it goes away and once when it is back; the loops keep
retrying every ~reconnect_period seconds. A nav_msgs/Path on ``/<robot>/plan`` is driven by pure
pursuit on the wheel odometry, rotating on the spot and then driving forward (the Rovio drives one
primitive at a time), stopping when the IR sensor sees an obstacle or the robot is unreachable.

Private parameters: ~robot (rovio1), ~host, ~port (80), ~user, ~password, ~timeout (2 s),
~drive_rate (5 Hz), ~report_rate (5 Hz), ~camera_rate (5 Hz, 0 disables), ~watchdog_timeout
(0.5 s), ~reconnect_period (1 s), ~max_linear (0.3 m/s at speed 1), ~max_angular (1.5 rad/s),
~ticks_per_metre, ~wheel_radius (m), ~northstar_units_per_metre (1000), ~initial_pose
("x y yaw": the map pose where odometry starts), ~follow_speed (0.25 m/s).
"""

from __future__ import annotations

import contextlib
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

import rospy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import BatteryState, CompressedImage
from tf2_msgs.msg import TFMessage

from davinci.msg import RovioNorthStar
from davinci.proxies.omni_odometry import (
    DEFAULT_TICKS_PER_METRE,
    DEFAULT_WHEEL_RADIUS_M,
    OmniOdometry,
)
from davinci.proxies.path_following import PathFollowing, initial_pose_param
from davinci.proxies.pure_pursuit import PursuitSettings
from davinci.proxies.rovio_client import RovioClient, RovioUnreachable
from davinci.proxies.rovio_protocol import (
    DriveCode,
    ManualDrive,
    RovioProtocolError,
    twist_to_manual_drive,
)
from davinci.ros import convert

STOP = ManualDrive(DriveCode.STOP, 10)
TURN_BEFORE_DRIVING = 0.15
"""Radians of heading error past which the Rovio rotates before it drives on (it cannot arc)."""


@dataclass(frozen=True)
class RovioSettings:
    robot: str = "rovio1"
    host: str = "192.168.10.18"
    port: int = 80
    user: str = ""
    password: str = ""
    timeout: float = 2.0
    drive_rate: float = 5.0
    report_rate: float = 5.0
    camera_rate: float = 5.0
    watchdog_timeout: float = 0.5
    reconnect_period: float = 1.0
    max_linear: float = 0.3
    max_angular: float = 1.5
    ticks_per_metre: float = DEFAULT_TICKS_PER_METRE
    wheel_radius: float = DEFAULT_WHEEL_RADIUS_M
    northstar_units_per_metre: float = 1000.0
    initial_pose: str = "0 0 0"
    follow_speed: float = 0.25

    @classmethod
    def from_params(cls) -> RovioSettings:
        defaults = cls()
        values = {}
        for name in cls.__dataclass_fields__:
            default = getattr(defaults, name)
            values[name] = type(default)(rospy.get_param(f"~{name}", default))
        settings = cls(**values)
        initial_pose_param(settings.initial_pose)
        settings.pursuit()
        return settings

    def pursuit(self) -> PursuitSettings:
        return PursuitSettings(
            speed=self.follow_speed,
            max_angular=self.max_angular,
            turn_in_place=TURN_BEFORE_DRIVING,
        )


class _LinkState:
    """Logs a robot going away once and coming back once, not every failed request."""

    def __init__(self, robot: str, address: str) -> None:
        self._robot, self._address = robot, address
        self._lock = threading.Lock()
        self._down_since: float | None = None

    def failed(self, error: Exception, retry_period: float) -> None:
        with self._lock:
            if self._down_since is None:
                self._down_since = time.monotonic()
                rospy.logerr(
                    f"rovio {self._robot} at {self._address} unreachable ({error}); "
                    f"retrying every {retry_period:.1f} s"
                )

    def succeeded(self) -> None:
        with self._lock:
            if self._down_since is not None:
                rospy.loginfo(
                    f"rovio {self._robot} at {self._address} reachable again after "
                    f"{time.monotonic() - self._down_since:.1f} s"
                )
                self._down_since = None

    @property
    def up(self) -> bool:
        return self._down_since is None


class RovioProxy:
    def __init__(self, settings: RovioSettings) -> None:
        self.settings = s = settings
        self._client = RovioClient(s.host, s.port, s.user, s.password, s.timeout)
        self._link = _LinkState(s.robot, self._client.address)
        self._odometry = OmniOdometry(s.ticks_per_metre, s.wheel_radius)
        self._command = STOP
        self._command_time = 0.0
        self._stop_sent = True
        self._command_lock = threading.Lock()
        self._last_ticks_time: float | None = None
        self._frame_number = 0
        self._odom_pub = rospy.Publisher(convert.topic(s.robot, "odom"), Odometry, queue_size=20)
        self._tf_pub = rospy.Publisher("/tf", TFMessage, queue_size=20)
        self._northstar_pub = rospy.Publisher(
            convert.topic(s.robot, "northstar"), RovioNorthStar, queue_size=10
        )
        self._battery_pub = rospy.Publisher(
            convert.topic(s.robot, "battery"), BatteryState, queue_size=10
        )
        self._camera_pub = rospy.Publisher(
            convert.topic(s.robot, "camera/image/compressed"), CompressedImage, queue_size=5
        )
        rospy.Subscriber(convert.topic(s.robot, "cmd_vel"), Twist, self._on_cmd_vel, queue_size=1)
        self._following = PathFollowing(s.robot, initial_pose_param(s.initial_pose), s.pursuit())

    def spin(self) -> None:
        loops = [
            (self.settings.drive_rate, self._drive_once),
            (self.settings.report_rate, self._report_once),
        ]
        if self.settings.camera_rate > 0:
            loops.append((self.settings.camera_rate, self._camera_once))
        threads = [
            threading.Thread(target=self._loop, args=loop, daemon=True, name=loop[1].__name__)
            for loop in loops
        ]
        for thread in threads:
            thread.start()
        rospy.spin()
        with self._command_lock:
            self._command = STOP
        # Shutting down anyway; an unreachable Rovio stops by itself after its command time.
        with contextlib.suppress(RovioUnreachable):
            self._client.manual_drive(STOP)

    def _loop(self, rate: float, step: Callable[[], bool]) -> None:
        """Run step at rate; step returns whether it talked to the robot."""
        period = 1.0 / rate
        while not rospy.is_shutdown():
            started = time.monotonic()
            try:
                if step():
                    self._link.succeeded()
            except RovioUnreachable as error:
                self._link.failed(error, self.settings.reconnect_period)
                self._stop_following(f"the robot is unreachable ({error})")
            except RovioProtocolError as error:
                rospy.logwarn_throttle(5.0, f"rovio {self.settings.robot}: {error}")
            wait = self.settings.reconnect_period if not self._link.up else period
            time.sleep(max(0.0, wait - (time.monotonic() - started)))

    def _on_cmd_vel(self, twist: Twist) -> None:
        self._following.stop("a cmd_vel arrived: the operator took over")
        self._set_velocity(twist.linear.x, twist.linear.y, twist.angular.z)

    def _set_velocity(self, forward: float, leftward: float, yaw_rate: float) -> None:
        s = self.settings
        command = twist_to_manual_drive(forward, leftward, yaw_rate, s.max_linear, s.max_angular)
        with self._command_lock:
            self._command, self._command_time = command, time.monotonic()
            self._stop_sent = False

    def _drive_once(self) -> bool:
        with self._command_lock:
            fresh = time.monotonic() - self._command_time <= self.settings.watchdog_timeout
            command = self._command if fresh else STOP
            if command == STOP:
                if self._stop_sent:
                    return False
                self._stop_sent = True
        if not fresh:
            rospy.logwarn(f"rovio {self.settings.robot}: cmd_vel stale; stopping")
        self._client.manual_drive(command)
        return True

    def _report_once(self) -> bool:
        report = self._client.report()
        ticks = self._client.wheel_ticks()
        now = time.monotonic()
        dt = 0.0 if self._last_ticks_time is None else now - self._last_ticks_time
        self._last_ticks_time = now
        odom = self._odometry
        odom.add_ticks(ticks.left, ticks.right, ticks.rear, dt)
        stamp = rospy.Time.now()
        robot = self.settings.robot
        message = convert.odometry_message(
            robot, stamp, (odom.x, odom.y, odom.theta), (odom.velocity[0], odom.velocity[2])
        )
        message.twist.twist.linear.y = odom.velocity[1]
        self._odom_pub.publish(message)
        self._tf_pub.publish(convert.odometry_transform(message))
        self._northstar_pub.publish(
            convert.northstar_message(robot, stamp, report, self.settings.northstar_units_per_metre)
        )
        self._battery_pub.publish(convert.rovio_battery_message(robot, stamp, report))
        self._follow_plan(report.obstacle, (odom.x, odom.y, odom.theta))
        return True

    def _follow_plan(self, obstacle: bool, pose: tuple[float, float, float]) -> None:
        if obstacle:
            self._stop_following("the IR sensor detected an obstacle", pose)
            return
        command = self._following.update(pose)
        if command is not None:
            self._set_velocity(command[0], 0.0, command[1])

    def _stop_following(self, reason: str, pose: tuple[float, float, float] | None = None) -> None:
        if self._following.stop(reason, pose):
            with self._command_lock:
                self._command, self._command_time = STOP, time.monotonic()
                self._stop_sent = False

    def _camera_once(self) -> bool:
        self._frame_number += 1
        jpeg = self._client.camera_frame(self._frame_number)
        self._camera_pub.publish(
            convert.camera_message(self.settings.robot, rospy.Time.now(), jpeg)
        )
        return True


def main() -> int:
    rospy.init_node("rovio_proxy")
    try:
        settings = RovioSettings.from_params()
    except (TypeError, ValueError) as error:
        rospy.logfatal(f"rovio_proxy: bad parameter: {error}")
        return 2
    RovioProxy(settings).spin()
    return 0
