"""The emulators' own protocol tables and physics against the proxies' (written independently).

The emulators carry what they know of the Roomba Open Interface and the Rovio API themselves
(davinci.emulators.oi_spec, .rovio_sim, .kinematics; test_structure checks that they import
nothing of davinci.proxies). Here each table and model is checked against the spec's own
figures and then against the proxy's, so that a wrong constant on one side fails a test; the
last test shows that a proxy table gone wrong is caught by a round trip through the emulator.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from davinci.emulators import oi_spec
from davinci.emulators.kinematics import move_body
from davinci.emulators.roomba_oi import RoombaSimulation
from davinci.emulators.rovio_sim import RovioSimulation, wheel_rolls
from davinci.proxies import oi_commands, oi_drive, oi_sensors, rovio_protocol
from davinci.proxies.diff_drive_odometry import MM_PER_COUNT, integrate_arc
from davinci.proxies.omni_odometry import WHEEL_MATRIX


def test_group_sizes_are_the_spec_figures() -> None:
    for group, (first, last, size) in oi_spec.GROUPS.items():
        singles = oi_spec.single_packets([group])
        assert singles == list(range(first, last + 1))
        assert sum(oi_spec.PACKETS[single][0] for single in singles) == size, group
    assert oi_spec.single_packets([7, 99]) is None


def test_packet_tables_agree_with_the_proxy() -> None:
    assert set(oi_spec.PACKETS) == set(oi_sensors.PACKET_FORMATS)
    for packet_id, (size, signed) in oi_spec.PACKETS.items():
        proxy = oi_sensors.PACKET_FORMATS[packet_id]
        assert (proxy.size, proxy.signed) == (size, signed), packet_id
    for group, (first, last, _) in oi_spec.GROUPS.items():
        assert list(oi_sensors.PACKET_GROUPS[group]) == list(range(first, last + 1))


def test_opcodes_and_constants_agree_with_the_proxy() -> None:
    for opcode in oi_commands.Opcode:  # every command the proxy sends, the emulator can parse
        assert opcode in oi_spec.DATA_BYTES or opcode in (oi_spec.STREAM, oi_spec.QUERY_LIST)
        assert getattr(oi_spec, opcode.name, opcode) == opcode
    assert oi_spec.VELOCITY_LIMIT_MM_S == oi_commands.MAX_WHEEL_VELOCITY_MM_S
    assert oi_spec.RADIUS_LIMIT_MM == oi_commands.MAX_RADIUS_MM
    assert oi_commands.RADIUS_STRAIGHT in oi_spec.STRAIGHT_RADII
    assert oi_spec.WHEEL_BASE_MM == oi_drive.WHEEL_BASE_MM
    assert math.isclose(oi_spec.MM_PER_ENCODER_COUNT, MM_PER_COUNT, rel_tol=1e-12)


@pytest.mark.parametrize(
    ("forward", "leftward", "yaw_rate"),
    [(0.3, 0, 0), (-0.3, 0, 0), (0, 0.3, 0), (0, -0.3, 0), (0.2, 0.2, 0), (0.2, -0.2, 0),
     (-0.2, 0.2, 0), (-0.2, -0.2, 0), (0, 0, 1.5), (0, 0, -1.5), (0.3, 0, 0.2)],
)  # fmt: skip
def test_rovio_drive_codes_move_the_emulator_as_the_proxy_means(forward, leftward, yaw_rate):
    command = rovio_protocol.twist_to_manual_drive(forward, leftward, yaw_rate, 0.3, 1.5)
    robot = RovioSimulation(command_duration=1.0)
    robot.manual_drive(int(command.drive), command.speed, now=0.0)
    robot.advance(0.1)
    fraction = (11 - command.speed) / 10  # the API's speeds: 1 fastest .. 10 slowest
    if abs(robot.theta) > 1e-9:  # the proxy chose a rotation: the way it was asked to turn
        assert robot.theta * yaw_rate > 0 and (robot.x, robot.y) == (0.0, 0.0)
        assert abs(robot.theta) / 0.1 == pytest.approx(1.5 * fraction)
    else:  # a translation: within 45 degrees of the asked direction, at the coded speed
        assert robot.x * forward + robot.y * leftward > math.hypot(robot.x, robot.y) * 0.7 * (
            math.hypot(forward, leftward)
        )
        assert math.hypot(robot.x, robot.y) / 0.1 == pytest.approx(0.3 * fraction)


def test_rovio_head_codes() -> None:
    robot = RovioSimulation()
    positions = []
    for code in (rovio_protocol.DriveCode.HEAD_UP, rovio_protocol.DriveCode.HEAD_MIDDLE):
        robot.manual_drive(int(code), 5, now=0.0)
        positions.append(robot.head_position)
    robot.manual_drive(int(rovio_protocol.DriveCode.HEAD_DOWN), 5, now=0.0)
    assert positions[0] > positions[1] > robot.head_position
    with pytest.raises(ValueError, match="no Rovio drive code 15"):
        robot.manual_drive(15, 5, now=0.0)


def test_stream_frames_decode_in_the_proxy() -> None:
    robot = RoombaSimulation()
    robot.receive(bytes([128, 132, 145, 0x00, 0xC8, 0xFF, 0x38]))  # Full, right 200, left -200
    robot.advance(0.5)
    robot.receive(bytes([148, 3, 100, 19, 20]))  # stream group 100, distance, angle
    frame = robot.stream_frame()
    assert frame[0] == oi_spec.STREAM_HEADER and sum(frame) % 256 == 0
    parser = oi_sensors.StreamFrameParser()
    (values,) = parser.feed(frame)
    assert parser.bad_frames == 0
    assert values[oi_sensors.OI_MODE] == oi_spec.MODE_FULL
    assert values[oi_sensors.RIGHT_ENCODER_COUNTS] > 0 > values[oi_sensors.LEFT_ENCODER_COUNTS]


@pytest.mark.parametrize(("v", "w"), [(0.3, 0.0), (0.3, 0.8), (-0.2, -1.4), (0.0, 2.0)])
def test_emulator_motion_is_the_proxy_arc(v: float, w: float) -> None:
    pose = move_body(1.0, -2.0, 0.4, v, 0.0, w, 1.5)
    assert pose == pytest.approx(integrate_arc(1.0, -2.0, 0.4, v * 1.5, w * 1.5), abs=1e-12)


def test_emulator_omni_wheels_are_the_proxy_geometry() -> None:
    rng = np.random.default_rng(3)
    for vx, vy, w in rng.uniform(-1, 1, size=(10, 3)):
        expected = WHEEL_MATRIX @ np.array([vx, vy, w * 0.11])
        np.testing.assert_allclose(wheel_rolls(vx, vy, w, 0.11), expected, atol=1e-12)


def test_a_wrong_proxy_table_fails_the_round_trip(monkeypatch: pytest.MonkeyPatch) -> None:
    """Had the proxy read encoder counts (43, 44) as unsigned, a robot driving backwards would
    decode as tens of thousands of counts forward: the emulator's own table exposes it."""
    robot = RoombaSimulation()
    robot.receive(bytes([128, 132, 145, 0xFF, 0x38, 0xFF, 0x38]))  # both wheels -200 mm/s
    robot.advance(0.25)
    robot.receive(bytes([148, 2, 43, 44]))
    frame = robot.stream_frame()
    (right,) = oi_sensors.StreamFrameParser().feed(frame)
    assert right[43] < 0 and right[44] < 0
    monkeypatch.setitem(oi_sensors.PACKET_FORMATS, 43, oi_sensors.PacketFormat(2, False))
    (wrong,) = oi_sensors.StreamFrameParser().feed(frame)
    assert wrong[43] != right[43] and wrong[43] > 30000
    assert math.isclose(wrong[43] - 65536, right[43])
