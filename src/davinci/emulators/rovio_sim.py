"""A simulated WowWee Rovio: manual drive primitives, NorthStar pose, wheel ticks, battery.

No I/O here; davinci.emulators.rovio_http serves it over HTTP. As on the real robot, a manual
drive command moves the robot only briefly (``command_duration``): a client keeps sending it to
keep moving. Speed code s drives at (11 - s) / 10 of the top speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from davinci.emulators.kinematics import move_body

# ManualDrive (rev.cgi?Cmd=nav&action=18) drive codes of the Rovio API specification, each
# with the body velocity direction (forward, leftward, yaw) it drives in.
DIAGONAL = math.sqrt(0.5)
DRIVE_DIRECTIONS = {
    0: (0.0, 0.0, 0.0),  # stop
    1: (1.0, 0.0, 0.0),  # forward
    2: (-1.0, 0.0, 0.0),  # backward
    3: (0.0, 1.0, 0.0),  # straight left
    4: (0.0, -1.0, 0.0),  # straight right
    5: (0.0, 0.0, 1.0),  # rotate left by speed
    6: (0.0, 0.0, -1.0),  # rotate right by speed
    7: (DIAGONAL, DIAGONAL, 0.0),  # diagonal forward left
    8: (DIAGONAL, -DIAGONAL, 0.0),  # diagonal forward right
    9: (-DIAGONAL, DIAGONAL, 0.0),  # diagonal backward left
    10: (-DIAGONAL, -DIAGONAL, 0.0),  # diagonal backward right
    17: (0.0, 0.0, 1.0),  # rotate left by 20 degrees
    18: (0.0, 0.0, -1.0),  # rotate right by 20 degrees
}
# GetReport "flags" bits (Rovio API specification): home position, obstacle seen by the front IR
# sensor, IR detector on.
FLAG_HOME, FLAG_OBSTACLE, FLAG_IR_ON = 0x1, 0x2, 0x4
TURNS_BY_20_DEGREES = (17, 18)
STOP = 0
# Head up, down and middle (codes 11, 12, 13) and the head position GetMCUReport then reports.
HEAD_POSITIONS = {11: 204, 12: 135, 13: 170}
FASTEST, SLOWEST = 1, 10  # speed codes

# The simulated wheel geometry (the API documents ticks, not geometry): omni wheels at
# ``wheel_radius`` from the centre, front left at +60 degrees, front right at -60 degrees, rear at
# 180 degrees; a positive tick rolls a front wheel's contact point forward and the rear one's to
# the left. Each row: the unit vector a wheel rolls along, and where it sits (unit circle).
_WHEELS = [
    (math.radians(-30), math.radians(60)),  # left
    (math.radians(30), math.radians(-60)),  # right
    (math.radians(90), math.radians(180)),  # rear
]


def wheel_rolls(vx: float, vy: float, w: float, wheel_radius: float) -> np.ndarray:
    """Metres per second each wheel (left, right, rear) rolls: the velocity of its contact
    point, v + w x p, along its rolling direction."""
    rolls = []
    for rolling, place in _WHEELS:
        px, py = wheel_radius * math.cos(place), wheel_radius * math.sin(place)
        contact = (vx - w * py, vy + w * px)
        rolls.append(contact[0] * math.cos(rolling) + contact[1] * math.sin(rolling))
    return np.array(rolls)


@dataclass
class RovioSimulation:
    """World frame = the NorthStar frame; poses in metres and radians."""

    max_linear: float = 0.3
    max_angular: float = 1.5
    command_duration: float = 0.4
    ticks_per_metre: float = 3000.0
    wheel_radius: float = 0.11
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
        """Act on a ManualDrive command; ValueError for a code the API does not define."""
        self.advance(now)
        if code in HEAD_POSITIONS:
            self.head_position = HEAD_POSITIONS[code]
            return
        if code not in DRIVE_DIRECTIONS:
            raise ValueError(f"no Rovio drive code {code}")
        direction = DRIVE_DIRECTIONS[code]
        fraction = (SLOWEST + 1 - speed) / SLOWEST  # 1 (fastest) -> 1.0 .. 10 (slowest) -> 0.1
        linear, angular = self.max_linear * fraction, self.max_angular * fraction
        self._velocity = (direction[0] * linear, direction[1] * linear, direction[2] * angular)
        duration = self.command_duration
        if code in TURNS_BY_20_DEGREES:
            duration = math.radians(20) / angular
        self._moving_until = now + duration if code != STOP else now

    def advance(self, now: float) -> None:
        """Move from the last call up to now (stopping when the last command's time ran out)."""
        if self._time is None:
            self._time = now
        dt = max(0.0, min(now, self._moving_until) - self._time)
        self._time = now
        if dt <= 0:
            return
        vx, vy, w = self._velocity
        self.x, self.y, self.theta = move_body(self.x, self.y, self.theta, vx, vy, w, dt)
        self._ticks += wheel_rolls(vx, vy, w, self.wheel_radius) * dt * self.ticks_per_metre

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
