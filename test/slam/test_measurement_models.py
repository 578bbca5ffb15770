"""Likelihood field, map correlation and the scan matcher on a room with known geometry."""

import numpy as np
import pytest
from slam_room import ANGLES, RESOLUTION, room_map, room_ranges

from davinci.slam.correlation import map_correlation
from davinci.slam.likelihood_field import likelihood_field_score, usable_beams
from davinci.slam.raycast import ray_buffer
from davinci.slam.scan_matcher import hill_climb

TRUE_POSE = np.array([3.1, 2.2, 0.3])
PARAMS = np.array([1, 0, 0.05, 0.075, -0.5])  # kernel, occupied above, sigma, lsigma, null
OFFSETS = [(0.06, 0.0, 0.0), (0.0, -0.06, 0.0), (0.0, 0.0, 0.03), (0.05, 0.04, -0.03)]


@pytest.fixture(scope="module")
def room():
    return room_map()


def field(room, pose):
    maps, geometry = room
    hits, directions = usable_beams(room_ranges(TRUE_POSE), ANGLES, 80.0, 30.0, 0)
    return likelihood_field_score(
        maps.tables[0],
        maps.tiles,
        np.array(geometry.to_list()),
        np.asarray(pose),
        hits,
        directions,
        1,
        0,
        0.05,
        0.075,
        -0.5,
    )


def test_likelihood_field_is_highest_at_the_true_pose(room):
    score, _, found = field(room, TRUE_POSE)
    assert found >= 170  # nearly every beam finds its wall within one cell
    for offset in OFFSETS:
        shifted = field(room, TRUE_POSE + offset)
        assert shifted[0] < score


def test_a_beam_without_a_wall_nearby_costs_the_null_likelihood(room):
    far = TRUE_POSE + np.array(
        [0.5, 0.5, 0.0]
    )  # every endpoint lands off the walls by 0.3 m or more
    _, log_likelihood, found = field(room, far)
    assert log_likelihood <= -0.5 / 0.075 * (180 - found)


def test_max_range_and_capped_beams_are_not_scored():
    ranges = np.array([1.0, 80.0, 35.0, 2.0])
    hits, _ = usable_beams(ranges, np.zeros(4), 80.0, 30.0, 0)
    np.testing.assert_allclose(hits[:, 0], [1.0, 2.0])
    hits, _ = usable_beams(np.ones(6), np.zeros(6), 80.0, 30.0, 1)
    assert len(hits) == 3


def test_hill_climbing_recovers_the_true_pose_from_an_odometry_error(room):
    maps, geometry = room
    hits, directions = usable_beams(room_ranges(TRUE_POSE), ANGLES, 80.0, 30.0, 0)
    for offset in OFFSETS:
        matched, score = hill_climb(
            maps.tables[0],
            maps.tiles,
            np.array(geometry.to_list()),
            TRUE_POSE + offset,
            np.zeros(3),
            hits,
            directions,
            PARAMS,
            np.array([0.05, 0.05]),
            5,
        )
        assert np.hypot(*(matched[:2] - TRUE_POSE[:2])) < 0.015
        assert abs(matched[2] - TRUE_POSE[2]) < 0.005
        assert score > 0


def test_map_correlation_peaks_at_the_true_pose_and_is_a_correlation(room):
    maps, geometry = room

    def rho(pose):
        return map_correlation(
            maps.tables[0],
            maps.tiles,
            np.array(geometry.to_list()),
            np.asarray(pose),
            room_ranges(TRUE_POSE),
            ANGLES,
            80.0,
            30.0,
            ray_buffer(30.0, RESOLUTION),
        )

    at_truth = rho(TRUE_POSE)
    assert 0.5 < at_truth <= 1.0
    for offset in OFFSETS:
        assert -1.0 <= rho(TRUE_POSE + offset) < at_truth
