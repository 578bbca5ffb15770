"""OI command bytes, sensor packet layout and stream frames against the published spec."""

from __future__ import annotations

import pytest

from davinci.emulators import oi_spec
from davinci.proxies import oi_commands as oi
from davinci.proxies import oi_drive
from davinci.proxies import oi_sensors as packets


def test_mode_and_stream_commands_are_the_spec_bytes() -> None:
    assert oi.encode_start() == bytes([128])
    assert oi.encode_mode("safe") == bytes([131])
    assert oi.encode_mode("full") == bytes([132])
    assert oi.encode_stream([7, 43, 44]) == bytes([148, 3, 7, 43, 44])
    assert oi.encode_query_list([22, 25]) == bytes([149, 2, 22, 25])
    assert oi.encode_pause_resume_stream(False) == bytes([150, 0])
    assert oi.encode_sensors(7) == bytes([142, 7])
    with pytest.raises(ValueError, match="unknown OI mode 'turbo'"):
        oi.encode_mode("turbo")


def test_drive_example_from_the_spec() -> None:
    # Create OI spec, Drive: reverse at -200 mm/s on a 500 mm radius is [137] [255] [56] [1] [244].
    assert oi.encode_drive(-200, 500) == bytes([137, 255, 56, 1, 244])
    assert oi.encode_drive(100, oi.RADIUS_STRAIGHT) == bytes([137, 0, 100, 0x80, 0x00])
    assert oi.encode_drive_direct(-100, 250) == bytes([145, 0xFF, 0x9C, 0x00, 0xFA])
    with pytest.raises(ValueError, match=r"outside -500\.\.500"):
        oi.encode_drive(501, 0)
    with pytest.raises(ValueError, match="radius 2001"):
        oi.encode_drive(100, 2001)


@pytest.mark.parametrize(
    ("linear", "angular", "expected"),
    [
        (0.2, 0.0, bytes([137, 0x00, 0xC8, 0x80, 0x00])),  # straight: radius 0x8000
        (0.0, 1.0, bytes([137, 0x00, 0x76, 0x00, 0x01])),  # CCW in place, wheels 117.5 mm/s
        (0.0, -1.0, bytes([137, 0x00, 0x76, 0xFF, 0xFF])),  # CW in place: radius -1
        (0.2, 0.5, bytes([137, 0x00, 0xC8, 0x01, 0x90])),  # arc of 400 mm to the left
        (-0.2, 0.5, bytes([137, 0xFF, 0x38, 0xFE, 0x70])),  # backing up, turning clockwise
        (0.1, 0.01, bytes([137, 0x00, 0x64, 0x80, 0x00])),  # 10 m radius > 2000: straight
        (0.0, 0.0, bytes([137, 0, 0, 0, 0])),
        (2.0, 0.0, bytes([137, 0x01, 0xF4, 0x80, 0x00])),  # clamped to 500 mm/s
    ],
)
def test_twist_to_drive(linear: float, angular: float, expected: bytes) -> None:
    assert oi_drive.drive_command(linear, angular) == expected


def test_drive_arc_too_fast_for_the_outer_wheel_keeps_its_radius() -> None:
    command = oi_drive.drive_command(0.5, 2.5)  # radius 200 mm, outer wheel would be 793 mm/s
    velocity = int.from_bytes(command[1:3], "big", signed=True)
    radius = int.from_bytes(command[3:5], "big", signed=True)
    assert radius == 200
    assert velocity * (200 + 117.5) / 200 == pytest.approx(500, abs=1)


def test_twist_to_drive_direct_scales_both_wheels() -> None:
    assert oi_drive.drive_direct_command(0.2, 0.0) == bytes([145, 0, 200, 0, 200])
    right, left = oi_drive.wheel_velocities(1.0, 2.0, 235.0)
    assert right == pytest.approx(500.0)
    assert left / right == pytest.approx((1000 - 235) / (1000 + 235))


def test_packet_sizes_match_the_spec_groups() -> None:
    # Quick reference: group 0 is 26 bytes, 1: 10, 2: 6, 3: 10, 4: 14, 5: 12, 6: 52, 100: 80,
    # 101: 28, 106: 12, 107: 9.
    sizes = {0: 26, 1: 10, 2: 6, 3: 10, 4: 14, 5: 12, 6: 52, 100: 80, 101: 28, 106: 12, 107: 9}
    assert {group: packets.packet_size(group) for group in sizes} == sizes
    with pytest.raises(packets.PacketError, match="unknown sensor packet id 99"):
        packets.expand_packet_ids([99])


def test_query_response_decodes_signed_and_unsigned() -> None:
    data = bytes([0x03, 0xFF, 0x38, 0x00, 0x5A, 0x3A, 0x98])  # bumps, -200 mm, 90 deg, 15000 mV
    values = packets.decode_query_response([7, 19, 20, 22], data)
    assert values == {7: 3, 19: -200, 20: 90, 22: 15000}
    with pytest.raises(packets.PacketError, match="left over"):
        packets.decode_query_response([7], bytes([1, 2]))


def _frame(values: dict[int, int]) -> bytes:
    """A stream frame as the emulator, written from the spec on its own, sends it."""
    return oi_spec.stream_frame(list(values), values)


def test_stream_frame_layout_and_checksum() -> None:
    frame = _frame({7: 1, 19: -5})
    assert frame[:2] == bytes([19, 5]) and frame[2:7] == bytes([7, 1, 19, 0xFF, 0xFB])
    assert sum(frame) % 256 == 0


def test_parser_splits_joins_and_drops_bad_frames() -> None:
    good = [_frame({7: i, 43: -i * 100, 44: i * 19}) for i in range(6)]
    bad = bytearray(_frame({7: 9, 43: 19, 44: 19}))
    bad[-1] ^= 0x5A
    stream = b"\x13\x02" + good[0] + good[1] + bytes(bad) + good[2] + good[3] + good[4]
    parser = packets.StreamFrameParser()
    decoded = []
    for i in range(0, len(stream), 3):  # the serial port hands over arbitrary chunks
        decoded += parser.feed(stream[i : i + 3])
    assert [frame[7] for frame in decoded] == [0, 1, 2, 3, 4]
    assert decoded[3] == {7: 3, 43: -300, 44: 57}
    assert parser.bad_frames == 2  # the fragment the port was opened in, and the corrupt frame
