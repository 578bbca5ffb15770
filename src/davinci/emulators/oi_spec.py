"""The iRobot Open Interface as the Roomba emulator speaks it, from iRobot's published documents.

Written from the Roomba 500 Open Interface Specification and the Create 2 Open Interface
Specification (based on the Roomba 600) and nothing else: the proxy under test
(davinci.proxies) has tables of its own, so a wrong opcode, packet size or constant on either
side makes the round-trip tests fail instead of agreeing with itself.

Commands are an opcode byte and its data bytes; 2-byte sensor values are sent high byte first.
A stream frame is ``[19][n-bytes][packet id][packet data]...[checksum]``: n-bytes counts the
bytes between itself and the checksum, and all bytes of the frame, checksum included, add up to
0 in their low byte.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

# Opcodes of the commands the emulator acts on (the spec's Commands Quick Reference).
START, SAFE, FULL, POWER, DRIVE, SONG, SENSORS = 128, 131, 132, 133, 137, 140, 142
DRIVE_DIRECT, STREAM, QUERY_LIST, PAUSE_RESUME_STREAM = 145, 148, 149, 150
STOP = 173  # Roomba 500 / Create 2: the OI goes Off


# Data bytes of every opcode with a fixed length: Baud 129, Control 130, Spot 134, Clean 135,
# Max 136, Motors 138, LEDs 139, Play 141, Seek Dock 143, PWM Motors 144, Drive PWM 146,
# Digital Outputs 147 and those above. Song (140), Stream (148) and Query List (149) carry a
# count byte of their own.
DATA_BYTES = {
    START: 0, 129: 1, 130: 0, SAFE: 0, FULL: 0, POWER: 0, 134: 0, 135: 0, 136: 0, DRIVE: 4,
    138: 1, 139: 3, 141: 1, SENSORS: 1, 143: 0, 144: 3, DRIVE_DIRECT: 4, 146: 4, 147: 1,
    PAUSE_RESUME_STREAM: 1, STOP: 0,
}  # fmt: skip

# OI modes as packet 35 reports them.
MODE_OFF, MODE_PASSIVE, MODE_SAFE, MODE_FULL = 0, 1, 2, 3

# Drive (137): velocity and radius limits, and the radius values with a special meaning.
VELOCITY_LIMIT_MM_S = 500
RADIUS_LIMIT_MM = 2000
STRAIGHT_RADII = (0x8000, 0x7FFF)  # as an unsigned 16-bit code
TURN_IN_PLACE_COUNTER_CLOCKWISE, TURN_IN_PLACE_CLOCKWISE = 1, -1

# Create 2 spec (Roomba 600): wheel base, wheel diameter and encoder counts per wheel turn.
WHEEL_BASE_MM = 235.0
WHEEL_DIAMETER_MM = 72.0
ENCODER_COUNTS_PER_TURN = 508.8
MM_PER_ENCODER_COUNT = math.pi * WHEEL_DIAMETER_MM / ENCODER_COUNTS_PER_TURN

# The Sensor Packets Quick Reference: packet id -> (data bytes, signed).
_U1, _U2, _S1, _S2 = (1, False), (2, False), (1, True), (2, True)
PACKETS: dict[int, tuple[int, bool]] = {
    7: _U1,  # bumps and wheel drops (bits: bump right, bump left, drop right, drop left)
    8: _U1,  # wall
    9: _U1, 10: _U1, 11: _U1, 12: _U1,  # cliff left, front left, front right, right
    13: _U1,  # virtual wall
    14: _U1,  # wheel overcurrents
    15: _U1,  # dirt detect
    16: _U1,  # unused
    17: _U1,  # infrared character omni
    18: _U1,  # buttons
    19: _S2,  # distance, mm since last read
    20: _S2,  # angle, degrees since last read
    21: _U1,  # charging state 0..5
    22: _U2,  # voltage, mV
    23: _S2,  # current, mA (negative: discharging)
    24: _S1,  # temperature, degrees C
    25: _U2,  # battery charge, mAh
    26: _U2,  # battery capacity, mAh
    27: _U2,  # wall signal
    28: _U2, 29: _U2, 30: _U2, 31: _U2,  # cliff signals
    32: _U1,  # unused
    33: _U2,  # unused
    34: _U1,  # charging sources available
    35: _U1,  # OI mode
    36: _U1,  # song number
    37: _U1,  # song playing
    38: _U1,  # number of stream packets
    39: _S2, 40: _S2, 41: _S2, 42: _S2,  # requested velocity, radius, right and left velocity
    43: _S2, 44: _S2,  # left and right encoder counts (roll over)
    45: _U1,  # light bumper
    46: _U2, 47: _U2, 48: _U2, 49: _U2, 50: _U2, 51: _U2,  # light bump signals
    52: _U1, 53: _U1,  # infrared character left, right
    54: _S2, 55: _S2, 56: _S2, 57: _S2,  # left, right, main brush, side brush motor currents
    58: _U1,  # stasis
}  # fmt: skip
# Group packets: the first and last single packet they stand for, and their size in bytes as
# the spec lists it (checked against the table above by the tests).
GROUPS: dict[int, tuple[int, int, int]] = {
    0: (7, 26, 26),
    1: (7, 16, 10),
    2: (17, 20, 6),
    3: (21, 26, 10),
    4: (27, 34, 14),
    5: (35, 42, 12),
    6: (7, 42, 52),
    100: (7, 58, 80),
    101: (43, 58, 28),
    106: (46, 51, 12),
    107: (54, 58, 9),
}
BUMPS_WHEEL_DROPS, CLIFF_LEFT, CLIFF_RIGHT = 7, 9, 12
DISTANCE, ANGLE = 19, 20
CHARGING_STATE, VOLTAGE, CURRENT, BATTERY_CHARGE, BATTERY_CAPACITY = 21, 22, 23, 25, 26
OI_MODE = 35
LEFT_ENCODER, RIGHT_ENCODER = 43, 44
STREAM_HEADER = 19


def single_packets(packet_ids: Sequence[int]) -> list[int] | None:
    """The single packets ``packet_ids`` stand for, in the order their data is sent; None if
    one of them is no packet of the spec."""
    singles: list[int] = []
    for packet_id in packet_ids:
        if packet_id in GROUPS:
            first, last, _ = GROUPS[packet_id]
            singles += range(first, last + 1)
        elif packet_id in PACKETS:
            singles.append(packet_id)
        else:
            return None
    return singles


def packet_data(packet_id: int, value: int) -> bytes:
    """A single packet's data bytes, high byte first (signed ones in two's complement)."""
    size, signed = PACKETS[packet_id]
    return value.to_bytes(size, "big", signed=signed)


def sensor_data(packet_ids: Sequence[int], values: dict[int, int]) -> bytes:
    """The answer to Sensors (142) or Query List (149): the packets' data bytes, concatenated."""
    singles = single_packets(packet_ids) or []
    return b"".join(packet_data(single, values[single]) for single in singles)


def stream_frame(packet_ids: Sequence[int], values: dict[int, int]) -> bytes:
    """One checksummed frame of a Stream (148) of ``packet_ids`` (groups allowed)."""
    body = bytearray()
    for packet_id in packet_ids:
        body.append(packet_id)
        body += sensor_data([packet_id], values)
    frame = bytes([STREAM_HEADER, len(body)]) + bytes(body)
    return frame + bytes([(256 - sum(frame) % 256) % 256])
