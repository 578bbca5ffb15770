"""A scan's weight counts its beams as independent only as far apart as independent_beam_angle."""

import math

import numpy as np
import pytest

from davinci.backends import get_backend
from davinci.pipeline.single import run_mapping
from davinci.sim import simulate
from davinci.slam.config import SlamConfig
from davinci.slam.resampling import independent_beam_fraction

ONE_DEGREE = math.radians(1.0)


def test_denser_lasers_count_a_fraction_of_each_beam():
    sick = np.radians(np.arange(-90.0, 90.0, 1.0))
    assert independent_beam_fraction(sick, ONE_DEGREE) == 1.0
    assert independent_beam_fraction(np.radians(np.arange(-90, 90, 0.5)), ONE_DEGREE) == (
        pytest.approx(0.5, rel=1e-9)
    )
    assert independent_beam_fraction(np.radians(np.arange(-135, 135, 0.25)), ONE_DEGREE) == (
        pytest.approx(0.25, rel=1e-9)
    )
    # Sparser than the angle: every beam counts once, never more.
    assert independent_beam_fraction(np.radians(np.arange(-90, 90, 2.0)), ONE_DEGREE) == 1.0
    assert independent_beam_fraction(np.radians(np.arange(-90, 90, 0.5)), 0.0) == 1.0


def _run(beams: int, independent_angle: float, route_fraction: float) -> dict:
    """The corridor loop's first ``route_fraction``, its laser's 180 deg in ``beams`` beams."""
    simulation = simulate(
        "corridor-loop",
        0,
        route_fraction=route_fraction,
        beams=beams,
        angle_increment=math.pi / beams,
    )
    config = SlamConfig(particles=20, seed=0, independent_beam_angle=independent_angle)
    result = run_mapping(simulation.stream, config, get_backend("local", workers=1))
    return {
        "trajectory": result.trajectory,
        "resamplings": result.report["resample_count"],
    }


def test_a_half_degree_laser_no_longer_squares_the_weights():
    # The first 37 m (184 scans): each weight the square root of the every-beam one, so the
    # filter resamples less often (2 against 5 times at seed 0).
    counted = _run(360, ONE_DEGREE, 0.3)
    every_beam = _run(360, 0.0, 0.3)
    assert 2 * counted["resamplings"] <= every_beam["resamplings"]


def test_a_one_degree_laser_is_weighted_as_before_to_the_bit():
    np.testing.assert_array_equal(
        _run(180, ONE_DEGREE, 0.15)["trajectory"], _run(180, 0.0, 0.15)["trajectory"]
    )
