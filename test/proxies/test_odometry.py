"""Dead reckoning: exact arcs, encoder roll-over and the omni-wheel inverse kinematics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from davinci.emulators.rovio_sim import wheel_rolls
from davinci.proxies.diff_drive_odometry import (
    MM_PER_COUNT,
    DiffDriveOdometry,
    encoder_delta,
    integrate_arc,
)
from davinci.proxies.omni_odometry import OmniOdometry, body_motion


def test_integrate_arc_quarter_circle() -> None:
    radius = 2.0
    x, y, theta = integrate_arc(0.0, 0.0, 0.0, math.pi * radius / 2, math.pi / 2)
    assert (x, y, theta) == pytest.approx((radius, radius, math.pi / 2))


def test_encoder_delta_rolls_over() -> None:
    assert encoder_delta(32760, -32766) == 10
    assert encoder_delta(-32766, 32760) == -10
    assert encoder_delta(5, 5) == 0


def test_distance_angle_square_closes() -> None:
    odometry = DiffDriveOdometry()
    for _ in range(4):
        odometry.add_distance_angle(1000, 0, 1.0)
        odometry.add_distance_angle(0, 90, 1.0)
    assert (odometry.x, odometry.y) == pytest.approx((0.0, 0.0), abs=1e-9)
    assert odometry.theta == pytest.approx(0.0, abs=1e-9)


def test_encoder_counts_turn_in_place_and_forward() -> None:
    odometry = DiffDriveOdometry(wheel_base_m=0.235)
    odometry.add_encoder_counts(100, 100, 0.0)  # baseline only
    assert (odometry.x, odometry.theta) == (0.0, 0.0)
    quarter_turn_counts = round(math.pi / 2 * 117.5 / MM_PER_COUNT)
    odometry.add_encoder_counts(100 - quarter_turn_counts, 100 + quarter_turn_counts, 1.0)
    assert odometry.theta == pytest.approx(math.pi / 2, abs=0.005)
    assert odometry.angular_velocity == pytest.approx(math.pi / 2, abs=0.005)
    metre = round(1000 / MM_PER_COUNT)
    odometry.add_encoder_counts(
        100 - quarter_turn_counts + metre, 100 + quarter_turn_counts + metre, 1
    )
    assert (odometry.x, odometry.y) == pytest.approx((0.0, 1.0), abs=0.005)


def test_omni_kinematics_round_trip() -> None:
    travel = wheel_rolls(0.3, -0.1, 0.2, wheel_radius=0.11)  # the emulator's geometry, 1 s
    assert body_motion(travel, radius=0.11) == pytest.approx((0.3, -0.1, 0.2))
    forward = wheel_rolls(1.0, 0.0, 0.0, wheel_radius=0.11)
    assert forward[0] == pytest.approx(forward[1]) and forward[2] == pytest.approx(0.0)


def test_omni_odometry_drives_sideways_while_turning() -> None:
    odometry = OmniOdometry(ticks_per_metre=1e6, wheel_radius=0.11)
    steps = 100
    for _ in range(steps):  # leftward 1 m while turning a quarter circle, in small steps
        ticks = wheel_rolls(0.0, 1.0 / steps, math.pi / 2 / steps, 0.11) * 1e6
        odometry.add_ticks(*np.round(ticks).astype(int), dt=0.01)
    assert odometry.theta == pytest.approx(math.pi / 2, abs=0.01)
    # Sideways along a quarter arc of radius 2/pi: ends at (-2/pi, 2/pi).
    assert (odometry.x, odometry.y) == pytest.approx((-2 / math.pi, 2 / math.pi), abs=0.01)
