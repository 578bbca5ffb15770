"""A simulated WowWee Rovio: manual drive primitives, NorthStar pose, wheel ticks, battery.

No I/O here; davinci.emulators.rovio_http serves it over HTTP. As on the real robot, a manual
drive command moves the robot only briefly (``command_duration``): a client keeps sending it to
keep moving. Speed code s drives at (11 - s) / 10 of the top speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from davinci.proxies.diff_drive_odometry import integrate_arc
from davinci.proxies.omni_odometry import (
    DEFAULT_TICKS_PER_METRE,
    DEFAULT_WHEEL_RADIUS_M,
    wheel_travel,
)
from davinci.proxies.rovio_protocol import DriveCode, speed_fraction

DIAGONAL = math.sqrt(0.5)
# Body velocity direction (forward, leftward, yaw) of each drive primitive.
_PRIMITIVES = {
    DriveCode.FORWARD: (1.0, 0.0, 0.0),
    DriveCode.BACKWARD: (-1.0, 0.0, 0.0),
    DriveCode.STRAIGHT_LEFT: (0.0, 1.0, 0.0),
    DriveCode.STRAIGHT_RIGHT: (0.0, -1.0, 0.0),
    DriveCode.ROTATE_LEFT: (0.0, 0.0, 1.0),
    DriveCode.ROTATE_RIGHT: (0.0, 0.0, -1.0),
    DriveCode.DIAGONAL_FORWARD_LEFT: (DIAGONAL, DIAGONAL, 0.0),
    DriveCode.DIAGONAL_FORWARD_RIGHT: (DIAGONAL, -DIAGONAL, 0.0),
    DriveCode.DIAGONAL_BACKWARD_LEFT: (-DIAGONAL, DIAGONAL, 0.0),
    DriveCode.DIAGONAL_BACKWARD_RIGHT: (-DIAGONAL, -DIAGONAL, 0.0),
    DriveCode.ROTATE_LEFT_20_DEGREES: (0.0, 0.0, 1.0),
    DriveCode.ROTATE_RIGHT_20_DEGREES: (0.0, 0.0, -1.0),
}
# GetReport "flags" bits (Rovio API specification): home position, obstacle seen by the front IR
# sensor, IR detector on.
FLAG_HOME, FLAG_OBSTACLE, FLAG_IR_ON = 0x1, 0x2, 0x4
HEAD_POSITIONS = {DriveCode.HEAD_UP: 204, DriveCode.HEAD_DOWN: 135, DriveCode.HEAD_MIDDLE: 170}


@dataclass
class RovioSimulation:
    """World frame = the NorthStar frame; poses in metres and radians."""

    max_linear: float = 0.3
    max_angular: float = 1.5
    command_duration: float = 0.4
    ticks_per_metre: float = DEFAULT_TICKS_PER_METRE
    wheel_radius: float = DEFAULT_WHEEL_RADIUS_M
    northstar_units_per_metre: float = 1000.0
    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0
    room: int = 0
    signal_strength: int = 30000
    battery: int = 120
    charging: int = 0
    head_position: int = 135
    obstacle: bool = False
    """Something in front of the IR sensor (tests raise it as a bump)."""
    _velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    _moving_until: float = 0.0
    _time: float | None = None
    _ticks: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def manual_drive(self, code: int, speed: int, now: float) -> None:
        self.advance(now)
        drive = DriveCode(code)
        if drive in HEAD_POSITIONS:
            self.head_position = HEAD_POSITIONS[drive]
            return
        direction = _PRIMITIVES.get(drive, (0.0, 0.0, 0.0))
        fraction = speed_fraction(speed)
        linear, angular = self.max_linear * fraction, self.max_angular * fraction
        self._velocity = (direction[0] * linear, direction[1] * linear, direction[2] * angular)
        duration = self.command_duration
        if drive in (DriveCode.ROTATE_LEFT_20_DEGREES, DriveCode.ROTATE_RIGHT_20_DEGREES):
            duration = math.radians(20) / angular
        self._moving_until = now + duration if drive != DriveCode.STOP else now

    def advance(self, now: float) -> None:
        """Move from the last call up to now (stopping when the last command's time ran out)."""
        if self._time is None:
            self._time = now
        dt = max(0.0, min(now, self._moving_until) - self._time)
        self._time = now
        if dt <= 0:
            return
        vx, vy, w = self._velocity
        heading = math.atan2(vy, vx)
        x, y, theta = integrate_arc(
            self.x, self.y, self.theta + heading, math.hypot(vx, vy) * dt, w * dt
        )
        self.x, self.y, self.theta = x, y, math.remainder(theta - heading, math.tau)
        self._ticks += (
            wheel_travel(vx * dt, vy * dt, w * dt, self.wheel_radius) * self.ticks_per_metre
        )

    def take_ticks(self) -> tuple[int, int, int]:
        """Whole ticks since the last MCU report (the remainder carries over)."""
        whole = np.trunc(self._ticks)
        self._ticks -= whole
        return int(whole[0]), int(whole[1]), int(whole[2])

    def report_text(self) -> str:
        """GetReport as the Rovio formats it."""
        units = self.northstar_units_per_metre
        fields = {
            "x": round(self.x * units),
            "y": round(self.y * units),
            "theta": f"{self.theta:.3f}",
            "room": self.room,
            "ss": self.signal_strength,
            "beacon": 0,
            "beacon_x": 0,
            "next_room": -1,
            "next_room_ss": 0,
            "state": 0,
            "ui_status": 0,
            "resistance": 0,
            "sm": 15,
            "pp": 0,
            "flags": f"{FLAG_HOME | FLAG_IR_ON | (FLAG_OBSTACLE if self.obstacle else 0):04X}",
            "brightness": 6,
            "resolution": 1,
            "video_compression": 1,
            "frame_rate": 20,
            "privilege": 0,
            "user_check": 1,
            "speaker_volume": 15,
            "mic_volume": 10,
            "wifi_ss": 233,
            "show_time": 0,
            "ddns_state": 0,
            "email_state": 0,
            "battery": self.battery,
            "charging": self.charging,
            "head_position": self.head_position,
            "ac_freq": 2,
        }
        pairs = "|".join(f"{key}={value}" for key, value in fields.items())
        return f"Cmd = nav\nresponses = 0|{pairs}\n"

    def mcu_report_text(self) -> str:
        """GetMCUReport: length, unused, then direction byte and 16-bit ticks per wheel, ..."""
        data = bytearray([15, 0])
        for ticks in self.take_ticks():
            data.append(0x02 if ticks < 0 else 0x00)
            data += min(abs(ticks), 0xFFFF).to_bytes(2, "big")
        data += bytes([0, self.head_position, self.battery, 0])
        return f"Cmd = nav\nresponses = {data.hex().upper()}\n"
