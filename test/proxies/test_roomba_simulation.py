"""The Roomba emulator's OI interpreter, byte by byte (no pty)."""

from __future__ import annotations

import math

import pytest

from davinci.emulators.roomba_oi import (
    MODE_FULL,
    MODE_OFF,
    MODE_PASSIVE,
    MODE_SAFE,
    RoombaSimulation,
)
from davinci.proxies import oi_sensors as packets


def test_modes_follow_the_spec() -> None:
    robot = RoombaSimulation()
    robot.receive(bytes([131, 137, 0, 100, 0x80, 0x00]))  # Safe and Drive before Start: ignored
    assert robot.mode == MODE_OFF and robot.right_mm_s == 0
    robot.receive(bytes([128]))
    assert robot.mode == MODE_PASSIVE
    robot.receive(bytes([137, 0, 100, 0x80, 0x00]))  # Drive is not available in Passive
    assert robot.right_mm_s == 0
    robot.receive(bytes([132]))
    assert robot.mode == MODE_FULL
    robot.receive(bytes([131]))
    assert robot.mode == MODE_SAFE


def test_commands_split_across_reads_and_unknown_bytes_skipped() -> None:
    robot = RoombaSimulation()
    stream = bytes([128, 131, 0x07, 137, 0xFF]), bytes([0x38, 0x01, 0xF4])
    for chunk in stream:
        robot.receive(chunk)
    assert robot.commands == [b"\x80", b"\x83", bytes([137, 255, 56, 1, 244])]
    assert robot.ignored_bytes == 1
    # -200 mm/s on a 500 mm radius: the centre moves at -200, so w = v / r = -0.4 rad/s.
    assert (robot.right_mm_s + robot.left_mm_s) / 2 == pytest.approx(-200)
    assert (robot.right_mm_s - robot.left_mm_s) / 235 == pytest.approx(-0.4)


def test_turn_in_place_and_distance_angle_reset_on_read() -> None:
    robot = RoombaSimulation()
    robot.receive(bytes([128, 132, 137, 0, 100, 0, 1]))  # CCW in place at 100 mm/s per wheel
    robot.advance(1.0)
    assert robot.theta == pytest.approx(200 / 235)
    answer = robot.receive(bytes([149, 2, packets.DISTANCE, packets.ANGLE]))
    values = packets.decode_query_response([packets.DISTANCE, packets.ANGLE], answer)
    assert values == {packets.DISTANCE: 0, packets.ANGLE: math.trunc(math.degrees(200 / 235))}
    again = robot.receive(bytes([149, 1, packets.ANGLE]))
    assert packets.decode_query_response([packets.ANGLE], again) == {packets.ANGLE: 0}


def test_safe_mode_cliff_stops_and_reverts_to_passive() -> None:
    robot = RoombaSimulation()
    robot.receive(bytes([128, 131, 145, 0, 200, 0, 200]))
    robot.cliffs[1] = True
    robot.advance(0.1)
    assert robot.mode == MODE_PASSIVE and robot.right_mm_s == robot.left_mm_s == 0
    answer = robot.receive(bytes([142, 1]))  # group 1: packets 7..16
    values = packets.decode_query_response([1], answer)
    assert values[packets.CLIFF_FRONT_LEFT] == 1 and values[packets.CLIFF_LEFT] == 0


def test_stream_frames_pause_and_resume() -> None:
    robot = RoombaSimulation()
    robot.receive(bytes([128, 148, 2, 7, 35]))
    robot.bump_left = True
    frame = robot.stream_frame()
    # [19][n-bytes 4][7][bump left][35][mode], then the checksum that makes the sum 0 mod 256
    assert frame == bytes([19, 4, 7, 2, 35, MODE_PASSIVE, 256 - (19 + 4 + 7 + 2 + 35 + 1)])
    robot.receive(bytes([150, 0]))
    assert robot.stream_frame() is None
    robot.receive(bytes([150, 1]))
    assert robot.stream_frame() is not None
