"""``roomba_proxy``: a ROS node standing in for an iRobot Roomba / Create on a serial link.

The link is any serial device pyserial opens: a USB cable, a Bluetooth RFCOMM port
(/dev/rfcomm0) or a Zigbee serial bridge. The node puts the robot in Safe (or Full) mode, streams
its sensors, turns ``/<robot>/cmd_vel`` into Drive (137) or Drive Direct (145) commands, and
publishes ``/<robot>/odom`` with ``/tf``, ``/<robot>/sensors`` (davinci/RoombaSensors) and
``/<robot>/battery`` (sensor_msgs/BatteryState). A watchdog stops the motors when cmd_vel goes
stale; a lost link is reopened every ``~reconnect_period`` seconds until it is back. A
nav_msgs/Path on ``/<robot>/plan`` is driven by pure pursuit on the robot's odometry
(davinci.proxies.path_following), stopping on a bump, a cliff, a wheel drop or a lost link.

Private parameters: ~robot (roomba1), ~port (/dev/ttyUSB0), ~baud (115200; a Create uses 57600),
~mode (safe|full), ~drive (drive|drive_direct), ~odometry (encoders|distance_angle),
~watchdog_timeout (0.5 s), ~reconnect_period (1.0 s), ~stream_timeout (1.0 s),
~status_rate (5 Hz, for sensors and battery), ~initial_pose ("x y yaw": the map pose where
odometry starts, for following plans), ~follow_speed (0.3 m/s).
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass

import rospy
import serial
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import BatteryState
from tf2_msgs.msg import TFMessage

from davinci.msg import RoombaSensors
from davinci.proxies import oi_sensors as oi
from davinci.proxies.diff_drive_odometry import DiffDriveOdometry
from davinci.proxies.oi_commands import encode_mode, encode_start, encode_stream
from davinci.proxies.oi_drive import (
    WHEEL_BASE_MM,
    drive_command,
    drive_direct_command,
    stop_command,
)
from davinci.proxies.path_following import PathFollowing, initial_pose_param
from davinci.proxies.pure_pursuit import PursuitSettings
from davinci.ros import convert

STATUS_PACKETS = [
    oi.BUMPS_WHEEL_DROPS,
    oi.CLIFF_LEFT,
    oi.CLIFF_FRONT_LEFT,
    oi.CLIFF_FRONT_RIGHT,
    oi.CLIFF_RIGHT,
    oi.CHARGING_STATE,
    oi.VOLTAGE,
    oi.CURRENT,
    oi.BATTERY_CHARGE,
    oi.BATTERY_CAPACITY,
    oi.OI_MODE,
]
ODOMETRY_PACKETS = {
    "encoders": [oi.LEFT_ENCODER_COUNTS, oi.RIGHT_ENCODER_COUNTS],
    "distance_angle": [oi.DISTANCE, oi.ANGLE],
}
READ_TIMEOUT_S = 0.05
BUMP_BITS = ("right bump", "left bump", "right wheel drop", "left wheel drop")
"""Bits 0..3 of packet 7 (Bumps and Wheel Drops)."""

# Left, front left, front right, right: the order RoombaSensors' cliff fields are filled in.
CLIFF_PACKETS = (oi.CLIFF_LEFT, oi.CLIFF_FRONT_LEFT, oi.CLIFF_FRONT_RIGHT, oi.CLIFF_RIGHT)
CLIFF_NAMES = ("left cliff", "front left cliff", "front right cliff", "right cliff")


@dataclass(frozen=True)
class RoombaSettings:
    robot: str = "roomba1"
    port: str = "/dev/ttyUSB0"
    baud: int = 115200
    mode: str = "safe"
    drive: str = "drive"
    odometry: str = "encoders"
    watchdog_timeout: float = 0.5
    reconnect_period: float = 1.0
    stream_timeout: float = 1.0
    status_rate: float = 5.0
    initial_pose: str = "0 0 0"
    follow_speed: float = 0.3

    @classmethod
    def from_params(cls) -> RoombaSettings:
        defaults = cls()
        settings = cls(
            **{
                name: rospy.get_param(f"~{name}", getattr(defaults, name))
                for name in cls.__dataclass_fields__
            }
        )
        encode_mode(settings.mode)  # fails early, naming the bad value
        initial_pose_param(settings.initial_pose)
        PursuitSettings(speed=settings.follow_speed)
        for name, value, allowed in (
            ("drive", settings.drive, ("drive", "drive_direct")),
            ("odometry", settings.odometry, tuple(ODOMETRY_PACKETS)),
        ):
            if value not in allowed:
                raise ValueError(f"~{name} is {value!r}; expected one of {allowed}")
        return settings


class RoombaProxy:
    """Serial link owner; :meth:`spin` reads and reconnects until ROS shuts down."""

    def __init__(self, settings: RoombaSettings) -> None:
        self.settings = settings
        robot = settings.robot
        self._odometry = DiffDriveOdometry(wheel_base_m=WHEEL_BASE_MM / 1000.0)
        self._parser = oi.StreamFrameParser()
        self._link: serial.Serial | None = None
        self._write_lock = threading.Lock()
        self._last_command_time = 0.0
        self._motors_on = False
        self._last_frame_time: float | None = None
        self._connected_at = 0.0
        self._last_status_time = 0.0
        self._oi_mode: int | None = None
        self._odom_pub = rospy.Publisher(convert.topic(robot, "odom"), Odometry, queue_size=50)
        self._tf_pub = rospy.Publisher("/tf", TFMessage, queue_size=50)
        self._sensors_pub = rospy.Publisher(
            convert.topic(robot, "sensors"), RoombaSensors, queue_size=10
        )
        self._battery_pub = rospy.Publisher(
            convert.topic(robot, "battery"), BatteryState, queue_size=10
        )
        rospy.Subscriber(convert.topic(robot, "cmd_vel"), Twist, self._on_cmd_vel, queue_size=1)
        self._following = PathFollowing(
            robot,
            initial_pose_param(settings.initial_pose),
            PursuitSettings(speed=settings.follow_speed),
        )
        rospy.Timer(rospy.Duration(0.05), self._watchdog)

    # --- link -----------------------------------------------------------------------------
    def spin(self) -> None:
        while not rospy.is_shutdown():
            if self._link is None and not self._connect():
                time.sleep(self.settings.reconnect_period)
                continue
            try:
                self._read_once()
            except (serial.SerialException, OSError) as error:
                rospy.logerr(
                    "roomba %s: serial link %s lost (%s); reconnecting every %.1f s",
                    self.settings.robot,
                    self.settings.port,
                    error,
                    self.settings.reconnect_period,
                )
                self._stop_following(f"serial link {self.settings.port} lost")
                self._drop_link()
        self._drop_link(stop_motors=True)

    def _connect(self) -> bool:
        s = self.settings
        try:
            link = serial.Serial(s.port, s.baud, timeout=READ_TIMEOUT_S, write_timeout=1.0)
        except (serial.SerialException, OSError) as error:
            rospy.logwarn_throttle(
                10.0, f"roomba {s.robot}: cannot open {s.port} ({error}); retrying"
            )
            return False
        self._link = link
        self._parser = oi.StreamFrameParser()
        self._odometry.reset_encoders()
        self._last_frame_time = None
        self._connected_at = time.monotonic()
        if not self._start_stream():
            self._drop_link()
            return False
        rospy.loginfo(
            "roomba %s: connected on %s at %d baud, %s mode, streaming %s odometry",
            s.robot,
            s.port,
            s.baud,
            s.mode,
            s.odometry,
        )
        return True

    def _start_stream(self) -> bool:
        """Start, mode, stop (the robot kept its last drive command if the link dropped), stream."""
        s = self.settings
        packets = STATUS_PACKETS + ODOMETRY_PACKETS[s.odometry]
        stop = stop_command(s.drive == "drive_direct")
        self._motors_on = False
        return self._write(encode_start() + encode_mode(s.mode) + stop + encode_stream(packets))

    def _drop_link(self, stop_motors: bool = False) -> None:
        link, self._link = self._link, None
        if link is None:
            return
        try:
            if stop_motors:
                link.write(stop_command(self.settings.drive == "drive_direct"))
            link.close()
        except (serial.SerialException, OSError):
            pass  # the link is already gone

    def _write(self, data: bytes) -> bool:
        with self._write_lock:
            link = self._link
            if link is None:
                return False
            try:
                link.write(data)
                return True
            except (serial.SerialException, OSError) as error:
                rospy.logerr(
                    f"roomba {self.settings.robot}: write to {self.settings.port} failed ({error})"
                )
                return False

    def _read_once(self) -> None:
        link = self._link
        assert link is not None
        data = link.read(max(1, link.in_waiting))
        now = time.monotonic()
        for values in self._parser.feed(data):
            self._on_frame(values, now)
        started = self._last_frame_time if self._last_frame_time is not None else self._connected_at
        if now - started > self.settings.stream_timeout:
            # The link is up but the robot is silent (it rebooted, or the OI was stopped).
            rospy.logwarn_throttle(
                10.0,
                f"roomba {self.settings.robot}: no sensor stream for "
                f"{now - started:.1f} s; restarting the OI",
            )
            self._connected_at = now
            self._last_frame_time = None
            self._stop_following("the robot stopped streaming its sensors")
            self._start_stream()

    # --- sensors --------------------------------------------------------------------------
    def _on_frame(self, values: dict[int, int], now: float) -> None:
        dt = 0.0 if self._last_frame_time is None else now - self._last_frame_time
        self._last_frame_time = now
        self._oi_mode = values[oi.OI_MODE]
        if self.settings.odometry == "encoders":
            self._odometry.add_encoder_counts(
                values[oi.LEFT_ENCODER_COUNTS], values[oi.RIGHT_ENCODER_COUNTS], dt
            )
        else:
            self._odometry.add_distance_angle(values[oi.DISTANCE], values[oi.ANGLE], dt)
        stamp = rospy.Time.now()
        odom = self._odometry
        message = convert.odometry_message(
            self.settings.robot,
            stamp,
            (odom.x, odom.y, odom.theta),
            (odom.linear_velocity, odom.angular_velocity),
        )
        self._odom_pub.publish(message)
        self._tf_pub.publish(convert.odometry_transform(message))
        if now - self._last_status_time >= 1.0 / self.settings.status_rate:
            self._last_status_time = now
            robot = self.settings.robot
            self._sensors_pub.publish(
                convert.roomba_sensors_message(
                    robot,
                    stamp,
                    values.get(oi.BUMPS_WHEEL_DROPS, 0),
                    [values.get(packet, 0) for packet in CLIFF_PACKETS],
                    values.get(oi.OI_MODE, 0),
                    self._parser.bad_frames,
                )
            )
            self._battery_pub.publish(
                convert.roomba_battery_message(
                    robot,
                    stamp,
                    values[oi.CHARGING_STATE],
                    values[oi.VOLTAGE],
                    values[oi.CURRENT],
                    values[oi.BATTERY_CHARGE],
                    values[oi.BATTERY_CAPACITY],
                )
            )
        self._follow_plan(values)

    def _follow_plan(self, values: dict[int, int]) -> None:
        pose = (self._odometry.x, self._odometry.y, self._odometry.theta)
        danger = hazard(values)
        if danger:
            self._stop_following(danger, pose)
            return
        command = self._following.update(pose)
        if command is not None:
            self._drive(*command)

    def _stop_following(self, reason: str, pose: tuple[float, float, float] | None = None) -> None:
        if self._following.stop(reason, pose):
            self._motors_on = False
            self._write(stop_command(self.settings.drive == "drive_direct"))

    # --- commands -------------------------------------------------------------------------
    def _on_cmd_vel(self, twist: Twist) -> None:
        self._following.stop("a cmd_vel arrived: the operator took over")
        self._drive(twist.linear.x, twist.angular.z)

    def _drive(self, linear: float, angular: float) -> None:
        encode = drive_direct_command if self.settings.drive == "drive_direct" else drive_command
        command = encode(linear, angular)
        self._last_command_time = time.monotonic()
        self._motors_on = any(command[1:])
        if self._motors_on and self._oi_mode == RoombaSensors.MODE_PASSIVE:
            # In Safe mode a cliff, a wheel drop or the charger drops the OI to Passive, where
            # Drive is ignored: a new motion command means the operator wants to go on.
            rospy.logwarn(
                f"roomba {self.settings.robot}: robot fell back to Passive mode (cliff, wheel "
                f"drop or charger); re-entering {self.settings.mode} mode to drive"
            )
            self._oi_mode = None  # until the stream reports the new mode
            command = encode_mode(self.settings.mode) + command
        if not self._write(command):
            rospy.logwarn_throttle(
                5.0, f"roomba {self.settings.robot}: not connected, cmd_vel dropped"
            )

    def _watchdog(self, _event: rospy.timer.TimerEvent) -> None:
        stale_for = time.monotonic() - self._last_command_time
        if self._motors_on and stale_for > self.settings.watchdog_timeout:
            self._motors_on = False
            rospy.logwarn(
                f"roomba {self.settings.robot}: no cmd_vel for {stale_for:.2f} s; stopping motors"
            )
            self._write(stop_command(self.settings.drive == "drive_direct"))


def hazard(values: dict[int, int]) -> str:
    """What in a sensor frame makes driving on unsafe (a bump, a wheel drop, a cliff), or ""."""
    bits = values[oi.BUMPS_WHEEL_DROPS]
    found = [name for bit, name in enumerate(BUMP_BITS) if bits & (1 << bit)]
    found += [
        name for packet, name in zip(CLIFF_PACKETS, CLIFF_NAMES, strict=True) if values[packet]
    ]
    return " and ".join(found) + " detected" if found else ""


def main() -> int:
    rospy.init_node("roomba_proxy")
    try:
        settings = RoombaSettings.from_params()
    except ValueError as error:
        rospy.logfatal(f"roomba_proxy: {error}")
        return 2
    RoombaProxy(settings).spin()
    return 0
