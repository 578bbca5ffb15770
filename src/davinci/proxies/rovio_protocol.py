"""The WowWee Rovio HTTP API (API Specification for Rovio, v1.2/v1.3): paths and responses.

Pure functions, no sockets. Every command is a GET on the robot's web server (HTTP basic auth):
``/rev.cgi?Cmd=nav&action=18&drive=D&speed=S`` drives manually (S: 1 fastest .. 10 slowest),
``action=1`` is GetReport (``Cmd = nav\\nresponses = 0|x=..|y=..|theta=..|...``), ``action=20`` is
GetMCUReport (a hex string of wheel ticks since the previous report) and ``/Jpeg/CamImg<n>.jpg``
is the current camera frame (any n; it only defeats caches).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import IntEnum
from typing import NamedTuple

GET_REPORT_PATH = "/rev.cgi?Cmd=nav&action=1"
GET_MCU_REPORT_PATH = "/rev.cgi?Cmd=nav&action=20"
MANUAL_DRIVE_ACTION = 18
FASTEST_SPEED, SLOWEST_SPEED = 1, 10

# GetReport battery: below 100 the robot switches off, 100..106 it heads home, up to 127 normal.
BATTERY_OFF, BATTERY_FULL = 100, 127
CHARGING = 80  # GetReport charging: 0..79 not charging, 80 charging

OBSTACLE_DETECTED = 0x02
"""GetReport flags bit: the front IR sensor sees an obstacle (Rovio API 1.2, GetReport)."""


class DriveCode(IntEnum):
    STOP = 0
    FORWARD = 1
    BACKWARD = 2
    STRAIGHT_LEFT = 3
    STRAIGHT_RIGHT = 4
    ROTATE_LEFT = 5
    ROTATE_RIGHT = 6
    DIAGONAL_FORWARD_LEFT = 7
    DIAGONAL_FORWARD_RIGHT = 8
    DIAGONAL_BACKWARD_LEFT = 9
    DIAGONAL_BACKWARD_RIGHT = 10
    HEAD_UP = 11
    HEAD_DOWN = 12
    HEAD_MIDDLE = 13
    ROTATE_LEFT_20_DEGREES = 17
    ROTATE_RIGHT_20_DEGREES = 18


class ManualDrive(NamedTuple):
    drive: DriveCode
    speed: int


class RovioProtocolError(ValueError):
    """A Rovio response that does not have the documented shape."""


def manual_drive_path(command: ManualDrive) -> str:
    if not FASTEST_SPEED <= command.speed <= SLOWEST_SPEED:
        raise ValueError(f"Rovio speed {command.speed} outside 1 (fastest) .. 10 (slowest)")
    return (
        f"/rev.cgi?Cmd=nav&action={MANUAL_DRIVE_ACTION}"
        f"&drive={int(command.drive)}&speed={command.speed}"
    )


def camera_path(frame_number: int) -> str:
    return f"/Jpeg/CamImg{frame_number}.jpg"


def speed_code(fraction: float) -> int:
    """Speed code for a fraction of full speed: 1.0 -> 1 (fastest), 0.1 -> 10 (slowest)."""
    return max(FASTEST_SPEED, min(SLOWEST_SPEED, round(11 - 10 * fraction)))


# Direction codes by the signs of (forward, leftward) translation.
_TRANSLATIONS = {
    (1, 0): DriveCode.FORWARD,
    (-1, 0): DriveCode.BACKWARD,
    (0, 1): DriveCode.STRAIGHT_LEFT,
    (0, -1): DriveCode.STRAIGHT_RIGHT,
    (1, 1): DriveCode.DIAGONAL_FORWARD_LEFT,
    (1, -1): DriveCode.DIAGONAL_FORWARD_RIGHT,
    (-1, 1): DriveCode.DIAGONAL_BACKWARD_LEFT,
    (-1, -1): DriveCode.DIAGONAL_BACKWARD_RIGHT,
}


def twist_to_manual_drive(
    forward: float, leftward: float, yaw_rate: float, max_linear: float, max_angular: float
) -> ManualDrive:
    """The manual drive command closest to a velocity command (m/s, m/s, rad/s).

    The Rovio drives one primitive at a time (translate in one of 8 directions, or rotate), so the
    strongest of translation and rotation, relative to the robot's top speeds, wins; a sideways
    component under 40% of the forward one (tan 22.5 degrees) does not make the motion diagonal.
    """
    linear = math.hypot(forward, leftward) / max_linear
    angular = abs(yaw_rate) / max_angular
    if max(linear, angular) < 0.05:
        return ManualDrive(DriveCode.STOP, SLOWEST_SPEED)
    if angular > linear:
        code = DriveCode.ROTATE_LEFT if yaw_rate > 0 else DriveCode.ROTATE_RIGHT
        return ManualDrive(code, speed_code(angular))
    threshold = math.tan(math.radians(22.5))
    signs = (
        _sign(forward) if abs(forward) > threshold * abs(leftward) else 0,
        _sign(leftward) if abs(leftward) > threshold * abs(forward) else 0,
    )
    return ManualDrive(_TRANSLATIONS[signs], speed_code(linear))


def _sign(value: float) -> int:
    return 1 if value > 0 else -1


@dataclass(frozen=True)
class RovioReport:
    """The GetReport fields the proxy uses; ``fields`` holds every field as text."""

    x: int
    y: int
    theta: float
    room: int
    signal_strength: int
    state: int
    battery: int
    charging: bool
    fields: dict[str, str] = field(default_factory=dict)

    @property
    def obstacle(self) -> bool:
        """The front IR sensor sees an obstacle (bit 2 of ``flags``, a hex field)."""
        try:
            return bool(int(self.fields.get("flags", "0"), 16) & OBSTACLE_DETECTED)
        except ValueError:
            raise RovioProtocolError(f"GetReport: bad flags {self.fields['flags']!r}") from None

    @property
    def battery_fraction(self) -> float:
        span = BATTERY_FULL - BATTERY_OFF
        return max(0.0, min(1.0, (self.battery - BATTERY_OFF) / span))


def response_body(text: str, source: str) -> str:
    """The text after ``responses = `` of a rev.cgi answer; a non-zero result code is an error."""
    for line in text.splitlines():
        key, sep, value = line.partition("=")
        if sep and key.strip() == "responses":
            return value.strip()
    raise RovioProtocolError(f"{source}: no 'responses =' line in {text[:80]!r}")


def parse_report(text: str) -> RovioReport:
    """GetReport (action=1): ``responses = 0|x=..|y=..|theta=..|room=..|ss=..|...``."""
    code, *pairs = response_body(text, "GetReport").split("|")
    if code.strip() != "0":
        raise RovioProtocolError(f"GetReport: response code {code.strip()!r} (0 is success)")
    fields = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep:
            raise RovioProtocolError(f"GetReport: field {pair!r} is not key=value")
        fields[key.strip()] = value.strip()
    try:
        return RovioReport(
            x=int(fields["x"]),
            y=int(fields["y"]),
            theta=float(fields["theta"]),
            room=int(fields["room"]),
            signal_strength=int(fields["ss"]),
            state=int(fields.get("state", "0")),
            battery=int(fields["battery"]),
            charging=int(fields.get("charging", "0")) >= CHARGING,
            fields=fields,
        )
    except KeyError as missing:
        raise RovioProtocolError(f"GetReport: field {missing} missing") from None
    except ValueError as error:
        raise RovioProtocolError(f"GetReport: bad number ({error})") from None


class WheelTicks(NamedTuple):
    """Signed encoder ticks since the previous MCU report (positive = the wheel's forward)."""

    left: int
    right: int
    rear: int


MCU_REPORT_BYTES = 15
_BACKWARD_BIT = 0x02  # in each wheel's direction byte


def parse_mcu_report(text: str) -> WheelTicks:
    """GetMCUReport (action=20): hex bytes; per wheel (left at byte 2, right at 5, rear at 8) a
    direction byte (bit 1 set = turning backward) then two bytes of ticks, high byte first."""
    body = response_body(text, "GetMCUReport")
    try:
        data = bytes.fromhex(body)
    except ValueError:
        raise RovioProtocolError(f"GetMCUReport: {body[:40]!r} is not hex") from None
    if len(data) < MCU_REPORT_BYTES:
        raise RovioProtocolError(f"GetMCUReport: {len(data)} bytes, expected {MCU_REPORT_BYTES}")

    def ticks(offset: int) -> int:
        count = int.from_bytes(data[offset + 1 : offset + 3], "big")
        return -count if data[offset] & _BACKWARD_BIT else count

    return WheelTicks(left=ticks(2), right=ticks(5), rear=ticks(8))
