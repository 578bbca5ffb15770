"""A simulated Roomba 500 behind its Open Interface: command interpreter, modes, sensors, motion.

No I/O here: :class:`RoombaSimulation` takes the bytes a host sends (``receive``), answers Sensors
and Query List requests, and advances a kinematic model in time (``advance``). The pty transport
(davinci.emulators.roomba_pty) drives it in real time. Behaviour follows the Roomba 500 OI
specification: Start enters Passive mode; Drive commands act only in Safe and Full modes; in Safe
mode a cliff or wheel drop stops the motors and reverts to Passive; distance and angle are
reported since they were last read.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from davinci.emulators import oi_spec as oi
from davinci.emulators.kinematics import move_body
from davinci.emulators.oi_spec import MODE_FULL, MODE_OFF, MODE_PASSIVE, MODE_SAFE

__all__ = ["MODE_FULL", "MODE_OFF", "MODE_PASSIVE", "MODE_SAFE", "RoombaSimulation"]

IDLE_CURRENT_MA = 150.0
MOTOR_CURRENT_MA_PER_MM_S = 0.6


@dataclass
class RoombaSimulation:
    """State of the simulated robot; poses in metres and radians, world frame = start pose."""

    wheel_base_mm: float = oi.WHEEL_BASE_MM
    mode: int = MODE_OFF
    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0
    right_mm_s: float = 0.0
    left_mm_s: float = 0.0
    bump_left: bool = False
    bump_right: bool = False
    wheel_drop_left: bool = False
    wheel_drop_right: bool = False
    cliffs: list[bool] = field(default_factory=lambda: [False] * 4)  # left .. right
    charge_mah: float = 2500.0
    capacity_mah: int = 2696
    charging_state: int = 0
    stream_ids: list[int] = field(default_factory=list)
    stream_paused: bool = False
    commands: list[bytes] = field(default_factory=list)  # every complete command received
    ignored_bytes: int = 0
    _distance_mm: float = 0.0
    _angle_deg: float = 0.0
    _left_counts: float = 0.0
    _right_counts: float = 0.0
    _pending: bytearray = field(default_factory=bytearray)

    # --- commands -------------------------------------------------------------------------
    def receive(self, data: bytes) -> bytes:
        """Interpret bytes from the host; return what the robot sends back (query answers)."""
        self._pending += data
        answer = bytearray()
        while self._pending:
            length = self._command_length(self._pending)
            if length is None:
                break
            if length == 0:  # not an opcode: the OI ignores it
                del self._pending[:1]
                self.ignored_bytes += 1
                continue
            command = bytes(self._pending[:length])
            del self._pending[:length]
            self.commands.append(command)
            answer += self._execute(command)
        return bytes(answer)

    @staticmethod
    def _command_length(buffer: bytearray) -> int | None:
        """Bytes of the command at the start of buffer, 0 if no opcode, None if incomplete."""
        opcode = buffer[0]
        if opcode in oi.DATA_BYTES:
            length = 1 + oi.DATA_BYTES[opcode]
        elif opcode in (oi.STREAM, oi.QUERY_LIST):
            length = None if len(buffer) < 2 else 2 + buffer[1]
        elif opcode == oi.SONG:
            length = None if len(buffer) < 3 else 3 + 2 * buffer[2]
        else:
            return 0
        return length if length is not None and len(buffer) >= length else None

    def _execute(self, command: bytes) -> bytes:
        opcode, data = command[0], command[1:]
        if opcode == oi.START:
            self.mode = MODE_PASSIVE
        elif self.mode == MODE_OFF:
            return b""  # only Start is heard while the OI is off
        elif opcode == oi.STOP:
            self.mode, self.stream_ids = MODE_OFF, []
            self._set_wheels(0, 0)
        elif opcode in (oi.SAFE, oi.FULL):
            self.mode = MODE_SAFE if opcode == oi.SAFE else MODE_FULL
        elif opcode == oi.POWER:
            self.mode = MODE_PASSIVE
            self._set_wheels(0, 0)
        elif opcode in (oi.DRIVE, oi.DRIVE_DIRECT):
            if self.mode in (MODE_SAFE, MODE_FULL):
                self._drive(opcode, data)
        elif opcode == oi.SENSORS:
            return self._query([data[0]])
        elif opcode == oi.QUERY_LIST:
            return self._query(list(data[1:]))
        elif opcode == oi.STREAM:
            self.stream_ids, self.stream_paused = list(data[1:]), False
        elif opcode == oi.PAUSE_RESUME_STREAM:
            self.stream_paused = data[0] == 0
        return b""

    def _drive(self, opcode: int, data: bytes) -> None:
        first = int.from_bytes(data[:2], "big", signed=True)
        second = int.from_bytes(data[2:], "big", signed=True)
        if opcode == oi.DRIVE_DIRECT:
            self._set_wheels(first, second)  # right wheel first
            return
        velocity, radius = first, second
        half_base = self.wheel_base_mm / 2.0
        if radius & 0xFFFF in oi.STRAIGHT_RADII or velocity == 0:
            self._set_wheels(velocity, velocity)
        elif radius == oi.TURN_IN_PLACE_COUNTER_CLOCKWISE:
            self._set_wheels(velocity, -velocity)
        elif radius == oi.TURN_IN_PLACE_CLOCKWISE:
            self._set_wheels(-velocity, velocity)
        else:
            self._set_wheels(
                velocity * (radius + half_base) / radius, velocity * (radius - half_base) / radius
            )

    def _set_wheels(self, right: float, left: float) -> None:
        limit = oi.VELOCITY_LIMIT_MM_S
        self.right_mm_s = max(-limit, min(limit, right))
        self.left_mm_s = max(-limit, min(limit, left))

    # --- sensors --------------------------------------------------------------------------
    def _query(self, packet_ids: list[int]) -> bytes:
        singles = oi.single_packets(packet_ids)
        if singles is None:
            return b""
        return oi.sensor_data(packet_ids, self.read_sensors(singles))

    def stream_frame(self) -> bytes | None:
        """The frame due now if a stream is active (and not paused), else None."""
        if not self.stream_ids or self.stream_paused:
            return None
        singles = oi.single_packets(self.stream_ids)
        if singles is None:
            return None
        return oi.stream_frame(self.stream_ids, self.read_sensors(singles))

    def read_sensors(self, packet_ids: list[int]) -> dict[int, int]:
        """Values of single packets; reading distance or angle restarts their count."""
        values = dict.fromkeys(packet_ids, 0)
        bits = (self.bump_right, self.bump_left, self.wheel_drop_right, self.wheel_drop_left)
        values[oi.BUMPS_WHEEL_DROPS] = sum(int(on) << i for i, on in enumerate(bits))
        for packet_id, on in zip(
            range(oi.CLIFF_LEFT, oi.CLIFF_RIGHT + 1), self.cliffs, strict=True
        ):
            values[packet_id] = int(on)
        if oi.DISTANCE in values:
            values[oi.DISTANCE] = whole = _clip16(math.trunc(self._distance_mm))
            self._distance_mm -= whole
        if oi.ANGLE in values:
            values[oi.ANGLE] = whole = _clip16(math.trunc(self._angle_deg))
            self._angle_deg -= whole
        values[oi.CHARGING_STATE] = self.charging_state
        values[oi.VOLTAGE] = round(14000 + 2000 * self.charge_mah / self.capacity_mah)
        values[oi.CURRENT] = -round(self.current_ma())
        values[oi.BATTERY_CHARGE] = round(self.charge_mah)
        values[oi.BATTERY_CAPACITY] = self.capacity_mah
        values[oi.OI_MODE] = self.mode
        values[oi.LEFT_ENCODER] = _wrap16(math.floor(self._left_counts))
        values[oi.RIGHT_ENCODER] = _wrap16(math.floor(self._right_counts))
        return {i: values[i] for i in packet_ids}

    def current_ma(self) -> float:
        """Battery discharge current: electronics plus motors in proportion to wheel speed."""
        wheels = abs(self.right_mm_s) + abs(self.left_mm_s)
        return IDLE_CURRENT_MA + MOTOR_CURRENT_MA_PER_MM_S * wheels

    # --- motion ---------------------------------------------------------------------------
    def advance(self, dt: float) -> None:
        """Move for dt seconds at the current wheel velocities (no slip)."""
        if self.mode == MODE_SAFE and (
            any(self.cliffs) or self.wheel_drop_left or self.wheel_drop_right
        ):
            self.mode = MODE_PASSIVE
            self._set_wheels(0, 0)
        d_right, d_left = self.right_mm_s * dt, self.left_mm_s * dt
        ds_mm, dtheta = (d_right + d_left) / 2.0, (d_right - d_left) / self.wheel_base_mm
        if dt > 0:
            self.x, self.y, self.theta = move_body(
                self.x, self.y, self.theta, ds_mm / 1000.0 / dt, 0.0, dtheta / dt, dt
            )
        self._distance_mm += ds_mm
        self._angle_deg += math.degrees(dtheta)
        self._left_counts += d_left / oi.MM_PER_ENCODER_COUNT
        self._right_counts += d_right / oi.MM_PER_ENCODER_COUNT
        self.charge_mah = max(0.0, self.charge_mah - self.current_ma() * dt / 3600.0)


def _clip16(value: int) -> int:
    return max(-32768, min(32767, value))


def _wrap16(value: int) -> int:
    return (value + 0x8000) % 0x10000 - 0x8000
