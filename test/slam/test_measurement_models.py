"""Likelihood field, map correlation and the scan matcher on a room with known geometry."""

import numpy as np
import pytest
from slam_room import ANGLES, RESOLUTION, room_map, room_ranges, scan_into

from davinci.slam.correlation import map_correlation
from davinci.slam.grid import GridGeometry
from davinci.slam.likelihood_field import likelihood_field_score, usable_beams
from davinci.slam.motion import motion_prior_weights
from davinci.slam.raycast import ray_buffer
from davinci.slam.scan_matcher import hill_climb
from davinci.slam.tiles import ParticleMaps

TRUE_POSE = np.array([3.1, 2.2, 0.3])
PARAMS = np.array([1, 0, 0.05, 0.075, -0.5])  # kernel, occupied above, sigma, lsigma, null
OFFSETS = [(0.06, 0.0, 0.0), (0.0, -0.06, 0.0), (0.0, 0.0, 0.03), (0.05, 0.04, -0.03)]
NO_PRIOR = np.zeros(2)
ALPHAS = (0.01, 0.0025, 0.0025, 0.01)
SHARP = np.array([1, 0, 0.005, 0.075, -0.5])  # the default matcher's sigma, 0.005 m^2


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
        matched, score, _ = hill_climb(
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
            NO_PRIOR,
        )
        assert np.hypot(*(matched[:2] - TRUE_POSE[:2])) < 0.015
        assert abs(matched[2] - TRUE_POSE[2]) < 0.005
        assert score > 0


def climb(maps, geometry, start, hits, directions, prior=NO_PRIOR):
    """The pose hill_climb matches a laser at ``start`` to on map 0, with SHARP's score."""
    return hill_climb(
        maps.tables[0],
        maps.tiles,
        np.array(geometry.to_list()),
        start.copy(),
        np.zeros(3),
        hits,
        directions,
        SHARP,
        np.array([0.05, 0.05]),
        5,
        prior,
    )[0]


def test_noisy_walls_do_not_pull_the_match_towards_the_robot():
    """A laser with 2 cm range noise drives along the room facing its far wall; matched from
    their true poses, its scans must come out where they were taken. Noise makes walls thick
    towards the robot (a short reading's cell is occupied once one visit in ten hits it); with
    the free cell looked at sqrt(2) cells back (GMapping's) only that layer counted, and every
    match came out 11 mm short of the far wall, which FastSLAM added up into maps 0.4-1.1 % too
    small (docs/slam.md)."""
    rng = np.random.default_rng(0)
    geometry = GridGeometry(-1.0, -1.0, RESOLUTION, 160, 120)
    maps = ParticleMaps.empty(1, geometry)
    poses = [
        np.array([x, 2.0 + 0.3 * np.sin(3 * x), 0.2 * np.cos(2 * x)])
        for x in np.arange(1.0, 4.0, 0.05)
    ]
    for pose in poses:
        scan_into(
            maps, geometry, pose, room_ranges(pose) + rng.normal(0, 0.02, ANGLES.size), ANGLES
        )
    errors = []
    for pose in poses[::3]:
        ranges = room_ranges(pose) + rng.normal(0, 0.02, ANGLES.size)
        hits, directions = usable_beams(ranges, ANGLES, 80.0, 30.0, 0)
        errors.append(climb(maps, geometry, pose, hits, directions) - pose)
    bias = np.mean(errors, axis=0)
    assert abs(bias[0]) < 0.003  # free cell sqrt(2) cells back: -0.011 m
    assert abs(bias[1]) < 0.003


def corridor_ranges(pose: np.ndarray) -> np.ndarray:
    """Exact ranges from ``pose`` to the walls y = 0 and y = 2 of an endless corridor (80 m,
    no return, where a beam runs on past the 30 m cap)."""
    sine = np.sin(pose[2] + ANGLES)
    with np.errstate(divide="ignore"):
        ranges = np.abs(np.where(sine > 0, 2.0 - pose[1], pose[1]) / sine)
    return np.where(ranges > 30.0, 80.0, ranges)


def test_the_motion_prior_holds_a_particle_where_the_scan_cannot_see():
    """Along a bare corridor the walls' mean hits are points a cell apart, so the score pulls a
    scan along the walls to where the last scans' endpoints lay; the climb alone followed that
    pull 2-14 cm from the motion sample. Weighed against the motion prior it stays near the
    sample along the corridor and still finds the walls across it."""
    rng = np.random.default_rng(0)
    geometry = GridGeometry(-20.0, -1.0, RESOLUTION, 800, 80)
    maps = ParticleMaps.empty(1, geometry)
    for x in np.arange(-2.0, 2.01, 0.2):
        pose = np.array([x, 1.0, 0.0])
        ranges = corridor_ranges(pose) + rng.normal(0.0, 0.01, ANGLES.size)
        scan_into(maps, geometry, pose, ranges, ANGLES, no_return_range=5.0)
    prior = motion_prior_weights((0.0, 0.2, 0.0), ALPHAS, 1.0)
    along = {"prior": [], "none": []}
    for x in (0.1, 0.5):
        truth = np.array([x, 1.0, 0.0])
        hits, directions = usable_beams(corridor_ranges(truth), ANGLES, 80.0, 30.0, 0)
        for start in truth + np.array([[0.04, 0.03, 0.0], [-0.04, -0.03, 0.02], [0.0, 0.0, 0.0]]):
            for name, weights in (("prior", prior), ("none", NO_PRIOR)):
                matched = climb(maps, geometry, start, hits, directions, weights)
                along[name].append(abs(matched[0] - start[0]))
                assert abs(matched[1] - truth[1]) < 0.02 and abs(matched[2]) < 0.01
    assert max(along["prior"]) < 0.05 and max(along["none"]) > 0.1
    assert np.mean(along["prior"]) < 0.5 * np.mean(along["none"])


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
