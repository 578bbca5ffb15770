"""Open Interface sensor packets: sizes, decoding, and the checksummed Stream (148) frame.

Packet sizes and signedness are the "Sensor Packets Quick Reference" tables of the Create OI and
Roomba 500 OI specifications. A stream frame is ``[19][n-bytes][id, data...]...[checksum]`` where
n-bytes counts the bytes between itself and the checksum, and the low byte of the sum of every byte
of the frame, checksum included, is 0.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

STREAM_HEADER = 19


@dataclass(frozen=True)
class PacketFormat:
    size: int
    signed: bool


def _formats() -> dict[int, PacketFormat]:
    u1, u2, s1, s2 = (
        PacketFormat(1, False),
        PacketFormat(2, False),
        PacketFormat(1, True),
        PacketFormat(2, True),
    )
    table = dict.fromkeys(range(7, 19), u1)  # bumps/drops, wall, cliffs, ..., buttons
    table.update({19: s2, 20: s2, 21: u1, 22: u2, 23: s2, 24: s1, 25: u2, 26: u2})
    table.update(dict.fromkeys(range(27, 32), u2))  # wall and cliff signals
    table.update({32: u1, 33: u2, 34: u1, 35: u1, 36: u1, 37: u1, 38: u1})
    table.update(dict.fromkeys(range(39, 43), s2))  # requested velocity/radius/wheel velocities
    table.update({43: s2, 44: s2, 45: u1})  # encoder counts roll over; light bumper bits
    table.update(dict.fromkeys(range(46, 52), u2))  # light bump signals
    table.update({52: u1, 53: u1})
    table.update(dict.fromkeys(range(54, 58), s2))  # motor currents
    table[58] = u1
    return table


PACKET_FORMATS: dict[int, PacketFormat] = _formats()

# Group packets stand for a contiguous run of single packets.
PACKET_GROUPS: dict[int, range] = {
    0: range(7, 27),
    1: range(7, 17),
    2: range(17, 21),
    3: range(21, 27),
    4: range(27, 35),
    5: range(35, 43),
    6: range(7, 43),
    100: range(7, 59),
    101: range(43, 59),
    106: range(46, 52),
    107: range(54, 59),
}

# Names of the packets the proxy uses.
BUMPS_WHEEL_DROPS = 7
CLIFF_LEFT, CLIFF_FRONT_LEFT, CLIFF_FRONT_RIGHT, CLIFF_RIGHT = 9, 10, 11, 12
DISTANCE = 19
ANGLE = 20
CHARGING_STATE = 21
VOLTAGE = 22
CURRENT = 23
BATTERY_CHARGE = 25
BATTERY_CAPACITY = 26
OI_MODE = 35
LEFT_ENCODER_COUNTS = 43
RIGHT_ENCODER_COUNTS = 44


class PacketError(ValueError):
    """Sensor data that does not match the OI packet layout."""


def expand_packet_ids(packet_ids: Iterable[int]) -> list[int]:
    """Single packet ids in the order their data appears (groups expanded)."""
    expanded: list[int] = []
    for packet_id in packet_ids:
        if packet_id in PACKET_GROUPS:
            expanded.extend(PACKET_GROUPS[packet_id])
        elif packet_id in PACKET_FORMATS:
            expanded.append(packet_id)
        else:
            raise PacketError(f"unknown sensor packet id {packet_id}")
    return expanded


def packet_size(packet_id: int) -> int:
    return sum(PACKET_FORMATS[i].size for i in expand_packet_ids([packet_id]))


def _decode_value(packet_id: int, data: bytes) -> int:
    fmt = PACKET_FORMATS[packet_id]
    code = {(1, False): ">B", (1, True): ">b", (2, False): ">H", (2, True): ">h"}
    return struct.unpack(code[fmt.size, fmt.signed], data)[0]


def decode_query_response(packet_ids: Sequence[int], data: bytes) -> dict[int, int]:
    """Values of a Sensors (142) or Query List (149) answer: the packets' data, concatenated."""
    values: dict[int, int] = {}
    offset = 0
    for packet_id in expand_packet_ids(packet_ids):
        size = PACKET_FORMATS[packet_id].size
        if offset + size > len(data):
            raise PacketError(f"answer ends inside packet {packet_id} ({len(data)} bytes)")
        values[packet_id] = _decode_value(packet_id, data[offset : offset + size])
        offset += size
    if offset != len(data):
        raise PacketError(f"{len(data) - offset} bytes left over after the requested packets")
    return values


def decode_stream_payload(payload: bytes) -> dict[int, int]:
    """Values of a stream frame's payload: ``[id][data]`` pairs, ids possibly groups."""
    values: dict[int, int] = {}
    offset = 0
    while offset < len(payload):
        packet_id = payload[offset]
        size = packet_size(packet_id)
        chunk = payload[offset + 1 : offset + 1 + size]
        if len(chunk) != size:
            raise PacketError(f"frame ends inside packet {packet_id}")
        values.update(decode_query_response([packet_id], chunk))
        offset += 1 + size
    return values


class StreamFrameParser:
    """Finds checksummed stream frames in a serial byte stream and decodes them.

    A frame whose checksum fails or whose payload does not parse is dropped and counted. If the
    next header byte sits right where the bad frame ends, only its content was damaged and parsing
    continues there; otherwise the parser resynchronises byte by byte (a data byte equal to 19
    looks like a header) until a valid frame, without counting the false starts on the way.
    """

    def __init__(self) -> None:
        self._buffer = bytearray()
        self._resynchronising = False
        self.good_frames = 0
        self.bad_frames = 0

    def feed(self, data: bytes) -> list[dict[int, int]]:
        """Add received bytes; return the values of every complete valid frame, in order."""
        self._buffer += data
        frames: list[dict[int, int]] = []
        while True:
            start = self._buffer.find(STREAM_HEADER)
            if start < 0:
                self._buffer.clear()
                return frames
            del self._buffer[:start]
            end = self._frame_end()
            if end is None:
                return frames
            values = self._decode(bytes(self._buffer[:end]))
            if values is not None:
                self.good_frames += 1
                self._resynchronising = False
                frames.append(values)
                del self._buffer[:end]
                continue
            if len(self._buffer) == end:
                return frames  # wait for the byte after the bad frame
            if self._resynchronising:
                del self._buffer[:1]
            elif self._buffer[end] == STREAM_HEADER:
                self.bad_frames += 1
                del self._buffer[:end]
            else:
                self.bad_frames += 1
                self._resynchronising = True
                del self._buffer[:1]

    def _frame_end(self) -> int | None:
        """End of the frame whose header starts the buffer, None until all its bytes arrived."""
        if len(self._buffer) < 2:
            return None
        end = 2 + self._buffer[1] + 1
        return end if len(self._buffer) >= end else None

    @staticmethod
    def _decode(frame: bytes) -> dict[int, int] | None:
        if sum(frame) & 0xFF:
            return None
        try:
            return decode_stream_payload(frame[2:-1])
        except PacketError:
            return None
