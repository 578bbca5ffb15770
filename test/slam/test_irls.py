"""The IRLS refinement of a scan match (scan_matcher.irls_refine, SlamConfig.irls_halvings).

On the synthetic room, whose walls pin down x, y and heading: the weighted Procrustes step is
exact on a known motion, the refinement's scores are the match score's to the bit and never
fall, it moves a pose that is millimetres off towards the true one, and with the option off the
matcher is the hill climb alone.
"""

import math

import numpy as np
import pytest
from slam_room import ANGLES, room_map, room_ranges

from davinci.slam.config import SlamConfig
from davinci.slam.likelihood_field import (
    likelihood_field_score,
    match_score,
    nearest_mean_hits,
    scan_frame,
    usable_beams,
)
from davinci.slam.scan_matcher import (
    _laser_pose,
    hill_climb,
    irls_refine,
    match_particles,
    weighted_procrustes,
)

ROBOT_POSE = np.array([3.1, 2.2, 0.3])
LASER_OFFSET = np.array([0.12, -0.03, 0.02])
"""A laser off the robot's centre and turned: the refinement must move the robot, not the laser."""
PARAMS = np.array([1, 0, 0.005, 0.075, -0.5])  # kernel, occupied above, sigma, lsigma, null
STEPS = np.array([0.05, 0.05])
OFFSETS = [
    (0.004, 0.0, 0.0),
    (0.0, -0.005, 0.0),
    (0.0, 0.0, math.radians(0.4)),
    (-0.003, 0.004, math.radians(-0.3)),
    (0.005, 0.005, math.radians(0.2)),
]


@pytest.fixture(scope="module")
def room():
    """(table, tiles, lattice, hits, directions): the room's map and the scan of a laser on a
    robot at ROBOT_POSE, LASER_OFFSET from its centre."""
    maps, geometry = room_map()
    laser = _laser_pose(ROBOT_POSE, LASER_OFFSET, np.empty(3))
    hits, directions = usable_beams(room_ranges(laser), ANGLES, 80.0, 30.0, 0)
    return maps.tables[0], maps.tiles, np.array(geometry.to_list()), hits, directions


def refine(room, start, iterations=5):
    table, tiles, lattice, hits, directions = room
    return irls_refine(
        table, tiles, lattice, start, LASER_OFFSET, hits, directions, PARAMS, iterations
    )


def score_at(room, pose):
    """The match score of the robot at ``pose`` (likelihood_field_score's, every beam)."""
    table, tiles, lattice, hits, directions = room
    laser = _laser_pose(pose, LASER_OFFSET, np.empty(3))
    return likelihood_field_score(
        table, tiles, lattice, laser, hits, directions, 1, 0, 0.005, 1, 0
    )[0]


def endpoint_error(room, pose):
    """Metres: the rms distance of the scan's endpoints with the robot at ``pose`` from where
    they are with it at ROBOT_POSE (one figure for translation and rotation together)."""
    hits = room[3]

    def endpoints(robot):
        x, y, heading = _laser_pose(robot, LASER_OFFSET, np.empty(3))
        cos, sin = math.cos(heading), math.sin(heading)
        return np.column_stack(
            [x + cos * hits[:, 0] - sin * hits[:, 1], y + sin * hits[:, 0] + cos * hits[:, 1]]
        )

    return math.sqrt(((endpoints(pose) - endpoints(ROBOT_POSE)) ** 2).sum(axis=1).mean())


def test_weighted_procrustes_recovers_a_rigid_motion_and_ignores_zero_weights():
    rng = np.random.default_rng(0)
    points = rng.uniform(-5.0, 5.0, (50, 2))
    rotation, t = 0.07, np.array([0.3, -0.2])
    rotated = np.array(
        [[math.cos(rotation), -math.sin(rotation)], [math.sin(rotation), math.cos(rotation)]]
    )
    means = points @ rotated.T + t
    weights = rng.uniform(0.1, 1.0, 50)
    means[:10] += rng.normal(0.0, 2.0, (10, 2))  # outliers, weighted 0
    weights[:10] = 0.0
    found = weighted_procrustes(points, means, weights)
    np.testing.assert_allclose(found, [rotation, *t], atol=1e-12)
    assert weighted_procrustes(points, means, np.zeros(50)) == (0.0, 0.0, 0.0)


def test_the_mean_hits_pass_scores_as_match_score_to_the_bit(room):
    table, tiles, lattice, hits, directions = room
    rng = np.random.default_rng(1)
    beams = len(hits)
    for pose in ROBOT_POSE + rng.normal(0.0, [0.01, 0.01, 0.005], (20, 3)):
        frame = scan_frame(table, tiles, lattice, _laser_pose(pose, LASER_OFFSET, np.empty(3)))
        points, means, weights, terms, squares = (
            np.empty((beams, 2)),
            np.empty((beams, 2)),
            *np.empty((3, beams)),
        )
        score = nearest_mean_hits(frame, hits, directions, 1, 0, 0.005, points, means, weights)
        order = np.arange(beams)
        assert score == match_score(
            frame, hits, directions, 1, 0, 0.005, -math.inf, order, terms, squares
        )
        np.testing.assert_array_equal(weights, terms)
        found = weights > 0
        distances = np.hypot(*(points - means).T)
        np.testing.assert_allclose(
            np.exp(-(distances[found] ** 2) / 0.005), weights[found], rtol=1e-12
        )
        # Within the 3 x 3 window: at most two cells diagonally.
        assert found.sum() > 0.8 * beams and (distances[found] < 2 * 0.05 * math.sqrt(2)).all()
        np.testing.assert_array_equal(means[~found], points[~found])


@pytest.mark.parametrize("offset", OFFSETS)
def test_irls_moves_a_pose_millimetres_off_towards_the_true_one(room, offset):
    start = ROBOT_POSE + offset
    start_score = score_at(room, start)
    refined, score = refine(room, start)
    assert score == score_at(room, refined)  # the match score at the pose, to the bit
    assert score > start_score
    # 4-19 mm off at the start, 2-3 mm after (the full climb: 1.6-5 mm); the room's mean hits
    # lie some centimetres apart along the walls, so the score's peak is not exactly the truth.
    assert endpoint_error(room, refined) < 0.6 * endpoint_error(room, start)


def test_irls_never_returns_a_lower_score_than_its_start(room):
    rng = np.random.default_rng(2)
    for start in ROBOT_POSE + rng.normal(0.0, [0.04, 0.04, 0.03], (30, 3)):
        start_score = score_at(room, start)
        for iterations in (1, 3):
            refined, score = refine(room, start, iterations)
            assert score >= start_score
            assert score == score_at(room, refined)
            if score == start_score:
                np.testing.assert_array_equal(refined, start)


def matched(room, start, irls_halvings, irls_iterations):
    table, tiles, lattice, hits, directions = room
    poses, scores, _ = match_particles(
        table[None],
        tiles,
        lattice,
        start[None],
        LASER_OFFSET,
        hits,
        directions,
        PARAMS,
        STEPS,
        5,
        6,  # never sparse
        irls_halvings,
        irls_iterations,
        np.zeros(2),  # no motion prior
    )
    return poses[0], scores[0]


def test_irls_halvings_replace_the_last_halvings_of_the_climb(room):
    rng = np.random.default_rng(3)
    table, tiles, lattice, hits, directions = room
    for start in ROBOT_POSE + rng.normal(0.0, [0.05, 0.05, 0.03], (6, 3)):
        climb = (table, tiles, lattice, start, LASER_OFFSET, hits, directions, PARAMS, STEPS)
        # Off: the hill climb of all five halvings to the bit, whatever the iterations.
        full_pose, full_score, _ = hill_climb(*climb, 5, np.zeros(2))
        for iterations in (1, 5):
            pose, score = matched(room, start, 0, iterations)
            np.testing.assert_array_equal(pose, full_pose)
            assert score == full_score
        # On: the climb's three halvings, then IRLS from there.
        short_pose, short_score, _ = hill_climb(*climb, 3, np.zeros(2))
        pose, score = matched(room, start, 2, 5)
        expected_pose, expected_score = refine(room, short_pose, 5)
        np.testing.assert_array_equal(pose, expected_pose)
        assert score == expected_score >= short_score


@pytest.mark.parametrize(
    ("changes", "named"),
    [
        ({"irls_halvings": -1}, "irls_halvings must be in [0, refinements = 5], got -1"),
        ({"irls_halvings": 6}, "irls_halvings must be in [0, refinements = 5], got 6"),
        ({"irls_halvings": 2, "irls_iterations": 0}, "irls_iterations must be >= 1, got 0"),
        ({"irls_halvings": 2, "sparse_halvings": 2}, "set one of them, got 2 and 2"),
    ],
)
def test_irls_options_out_of_range_are_named(changes, named):
    with pytest.raises(ValueError) as raised:
        SlamConfig(**changes)
    assert named in str(raised.value)
