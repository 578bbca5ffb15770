"""The scan matcher's score gives up only on candidates that cannot win: same climb to the bit.

Checked on a map that SLAM built from the first Intel scans, against the score with every beam
scored and against a hill climb written out here that scores every candidate in full.
"""

import math

import numpy as np
import pytest
from testpaths import INTEL_LOG

from davinci.io import open_scan_stream
from davinci.slam.config import SlamConfig
from davinci.slam.island import Island, IslandFilter
from davinci.slam.likelihood_field import (
    likelihood_field_score,
    match_score,
    scan_frame,
    usable_beams,
)
from davinci.slam.motion import motion_prior_weights
from davinci.slam.raycast import laser_poses_of
from davinci.slam.scan_matcher import _lowest_first, match_particles

KERNEL, OCCUPIED_ABOVE, SIGMA = 1, 0, 0.005
PARAMS = np.array([KERNEL, OCCUPIED_ABOVE, SIGMA, 0.075, -0.5])
STEPS = np.array([0.05, 0.05])
REFINEMENTS = 5
NEVER_SPARSE = REFINEMENTS + 1
NO_PRIOR = np.zeros(2)
PRIOR = motion_prior_weights((0.1, 0.3, -0.05), (0.01, 0.0025, 0.0025, 0.01), 1.0)
"""The default gain's motion prior for a 0.3 m step with a slight turn."""


@pytest.fixture(scope="module")
def intel():
    """(table, tiles, lattice, laser pose, hits, directions): particle 0's map after 40 Intel
    scans, its laser's pose and the beams of the last of them."""
    scans = open_scan_stream(INTEL_LOG)[:40]
    island = Island.starting_at(scans[0].odom_pose, 2)
    config = SlamConfig(particles=2, resolution=0.05, seed=3)
    mapper = IslandFilter(
        island, config, scans.max_range, scans.laser_offset, np.random.default_rng(3)
    )
    for scan in scans:
        mapper.process(scan)
    hits, directions = usable_beams(scans[-1].ranges, scans[-1].angles, scans.max_range, 30.0, 0)
    lattice = np.array(island.geometry.to_list())
    laser_pose = laser_poses_of(island.poses[:1], scans.laser_offset)[0]
    return island.maps.tables[0], island.maps.tiles, lattice, laser_pose, hits, directions


def given_up_score(intel, pose, to_beat, order=None):
    """The match score at ``pose`` if it may beat ``to_beat`` (beams scored in ``order``, by
    default in turn), else -inf."""
    table, tiles, lattice, _, hits, directions = intel
    order = np.arange(len(hits)) if order is None else order
    terms, squares = np.empty(len(hits)), np.empty(len(hits))
    return match_score(
        scan_frame(table, tiles, lattice, pose),
        hits,
        directions,
        KERNEL,
        OCCUPIED_ABOVE,
        SIGMA,
        to_beat,
        order,
        terms,
        squares,
    )


def full_score(intel, pose):
    """The match score at ``pose`` with every beam scored: the likelihood field's."""
    table, tiles, lattice, _, hits, directions = intel
    args = (table, tiles, lattice, pose, hits, directions, KERNEL, OCCUPIED_ABOVE, SIGMA)
    return likelihood_field_score(*args, 0.075, -0.5)[0]


def test_a_score_that_beats_the_bar_is_the_full_score_to_the_bit(intel):
    rng = np.random.default_rng(0)
    _, _, lattice, pose, hits, _ = intel
    width, height = lattice[2] * lattice[3], lattice[2] * lattice[4]
    near = pose + rng.normal(0.0, [0.03, 0.03, 0.02], (200, 3))
    # Poses anywhere on the grid and off it: endpoints outside, windows cut by its edges.
    anywhere = np.column_stack(
        [
            rng.uniform(lattice[0] - 10.0, lattice[0] + width + 10.0, 200),
            rng.uniform(lattice[1] - 10.0, lattice[1] + height + 10.0, 200),
            rng.uniform(-math.pi, math.pi, 200),
        ]
    )
    scores = [full_score(intel, p) for p in [*near, *anywhere]]
    assert full_score(intel, pose) > 0.5 * len(hits)  # the scan is in the map at this pose
    assert min(scores) == 0.0  # and some see nothing of it
    shuffled = rng.permutation(len(hits))
    for p, score in zip([*near, *anywhere], scores, strict=True):
        assert given_up_score(intel, p, -math.inf) == score
        assert given_up_score(intel, p, score - 1e-9) == score
        assert given_up_score(intel, p, score - 1.0, shuffled) == score


def test_a_score_is_given_up_only_when_it_cannot_beat_the_bar(intel):
    rng = np.random.default_rng(1)
    pose = intel[3]
    given_up = 0
    beams = len(intel[4])
    for p in pose + rng.normal(0.0, [0.05, 0.05, 0.03], (300, 3)):
        score = full_score(intel, p)
        order = rng.permutation(beams) if rng.uniform() < 0.5 else np.arange(beams)
        for to_beat in (score - 1e-9, score, score + 1e-9, score + 5.0, rng.uniform(0, 200)):
            result = given_up_score(intel, p, to_beat, order)
            if result == -math.inf:
                given_up += 1
                assert score <= to_beat
            else:
                assert result == score
    assert given_up > 300  # the bars above the score do make it give up


def test_the_beams_are_ordered_in_runs_of_neighbours_lowest_first():
    terms = np.random.default_rng(4).uniform(0.0, 1.0, 181)
    order = _lowest_first(terms, 8, np.empty(181, np.int64))
    np.testing.assert_array_equal(np.sort(order), np.arange(181))
    runs = np.split(order, np.flatnonzero(np.diff(order) != 1) + 1)
    assert all(run[0] % 8 == 0 and len(run) == min(8, 181 - run[0]) for run in runs)
    sums = [terms[run].sum() for run in runs]
    assert sums == sorted(sums) and len(runs) == 23


def every_second_beam(intel):
    """``intel`` with every second of its beams."""
    table, tiles, lattice, pose, hits, directions = intel
    sparse = [np.ascontiguousarray(beams[::2]) for beams in (hits, directions)]
    return table, tiles, lattice, pose, *sparse


def climb_scoring_every_candidate(intel, start, revisits, sparse_from=NEVER_SPARSE, prior=NO_PRIOR):
    """GMapping's optimize as the scan matcher runs it, every candidate scored in full, from
    step halving ``sparse_from`` on with every second beam, each candidate's score less the
    motion prior's penalty w_xy |dxy|^2 + w_theta dtheta^2 from ``start`` (``prior`` = (w_xy,
    w_theta)); ``revisits`` counts the candidates the climb had scored before, to the bit.
    Returns (pose, score there)."""

    def objective(pose, score):
        dx, dy, dtheta = pose - start
        return score - (prior[0] * (dx * dx + dy * dy) + prior[1] * dtheta * dtheta)

    current, current_score = start.copy(), full_score(intel, start)
    current_objective = current_score
    scored = {tuple(current)}
    linear, angular = STEPS
    best_objective, refinement, came_back = -math.inf, 0, -1
    while current_objective > best_objective or refinement < REFINEMENTS:
        if best_objective >= current_objective:
            refinement += 1
            linear, angular = linear * 0.5, angular * 0.5
            if refinement == sparse_from:
                intel = every_second_beam(intel)
                current_score, scored = full_score(intel, current), {tuple(current)}
                current_objective = objective(current, current_score)
        best_objective, best_candidate, taken = current_objective, current.copy(), -1
        for move in range(6):
            if move == came_back:
                continue
            candidate = current.copy()
            candidate[move // 2] += (1.0 if move % 2 == 0 else -1.0) * (
                angular if move // 2 == 2 else linear
            )
            revisits[0] += tuple(candidate) in scored
            scored.add(tuple(candidate))
            score = full_score(intel, candidate)
            if objective(candidate, score) > current_objective:
                current_score, best_candidate, taken = score, candidate, move
                current_objective = objective(candidate, score)
        current = best_candidate
        came_back = taken ^ 1 if taken >= 0 else -1
    return current, current_score


def climb(intel, start, sparse_from, prior=NO_PRIOR):
    """The scan matcher's climb from ``start`` (match_particles on one particle): (matched
    pose, score)."""
    return climb_and_weigh(intel, start, sparse_from, prior)[:2]


def climb_and_weigh(intel, start, sparse_from, prior=NO_PRIOR):
    """match_particles on one particle: (matched pose, score, log-likelihood)."""
    table, tiles, lattice, _, hits, directions = intel
    matched, scores, log_likelihoods = match_particles(
        table[None],
        tiles,
        lattice,
        start[None],
        np.zeros(3),
        hits,
        directions,
        PARAMS,
        STEPS,
        REFINEMENTS,
        sparse_from,
        0,
        1,
        prior,
    )
    return matched[0], scores[0], log_likelihoods[0]


@pytest.mark.parametrize("prior", [NO_PRIOR, PRIOR], ids=["score alone", "motion prior"])
def test_the_hill_climb_ends_where_scoring_every_candidate_in_full_does(intel, prior):
    """Also with the motion prior: a candidate is given up only when its score cannot beat the
    best objective plus its penalty."""
    pose = intel[3]
    rng = np.random.default_rng(2)
    moved, revisits = 0, [0]
    for start in pose + rng.normal(0.0, [0.08, 0.08, 0.04], (12, 3)):
        matched, score = climb(intel, start, NEVER_SPARSE, prior)
        expected, expected_score = climb_scoring_every_candidate(
            intel, start, revisits, prior=prior
        )
        np.testing.assert_array_equal(matched, expected)
        assert score == expected_score
        moved += int(np.hypot(*(matched[:2] - start[:2])) > 0.02)
    assert moved >= 6  # the climbs did go somewhere
    assert revisits[0] > 0  # and came back to poses scored before, which the matcher skips


def test_the_last_halvings_on_every_second_beam_end_where_scoring_those_in_full_does(intel):
    """From halving 4 of 5 on the climb scores every second beam (SlamConfig.sparse_halvings
    2): the same climb to the bit as scoring every candidate on them in full."""
    pose, beams = intel[3], len(intel[4])
    rng = np.random.default_rng(5)
    differ = 0
    for start in pose + rng.normal(0.0, [0.08, 0.08, 0.04], (12, 3)):
        matched, score = climb(intel, start, 4)
        expected, expected_score = climb_scoring_every_candidate(intel, start, [0], 4)
        np.testing.assert_array_equal(matched, expected)
        assert score == expected_score <= (beams + 1) // 2  # a score of the sparse beams
        differ += not np.array_equal(matched, climb(intel, start, NEVER_SPARSE)[0])
    assert differ > 0  # and the sparse beams did end some climbs elsewhere


@pytest.mark.parametrize("sparse_from", [NEVER_SPARSE, 4])
def test_the_matcher_weighs_the_pose_it_ends_on_as_the_likelihood_field_does(intel, sparse_from):
    """The climb's log-likelihood comes from its own terms at the pose it ends on (after
    sparse halvings, from every beam again): likelihood_field_score's, to the bit."""
    table, tiles, lattice, pose, hits, directions = intel
    rng = np.random.default_rng(7)
    for start in pose + rng.normal(0.0, [0.08, 0.08, 0.04], (8, 3)):
        matched, _, log_likelihood = climb_and_weigh(intel, start, sparse_from)
        args = (table, tiles, lattice, matched, hits, directions, KERNEL, OCCUPIED_ABOVE, SIGMA)
        assert log_likelihood == likelihood_field_score(*args, *PARAMS[3:])[1]


def test_a_particle_whose_scan_matches_nothing_keeps_its_pose_and_is_weighed_there(intel):
    """Far outside the map no beam finds an obstacle: the score is 0, the pose the start, the
    log-likelihood every beam's null term (on sparse halvings too)."""
    beams = len(intel[4])
    start = intel[3] + np.array([500.0, 500.0, 0.0])
    for sparse_from in (NEVER_SPARSE, 4):
        matched, score, log_likelihood = climb_and_weigh(intel, start, sparse_from)
        np.testing.assert_array_equal(matched, start)
        assert score == 0.0
        assert log_likelihood == pytest.approx(beams * PARAMS[4] / PARAMS[3])
