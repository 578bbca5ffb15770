"""The scan-matching proposal: each particle's scan aligned to its own map (GMapping's optimizer).

From the pose drawn from the motion model, a steepest-ascent hill climb over the six moves
(+-x, +-y, +-theta) maximises the likelihood field match score; when no move improves, the steps
are halved, ``refinements`` times (Grisetti et al. 2007, Sec. IV; GMapping lstep/astep/iterations).
The matched pose is the mode of the improved proposal p(x_t | m, z_t, x_{t-1}, u_t).
The score is the likelihood field's (davinci.slam.likelihood_field): per beam, the nearest
obstacle seen from free space, measured to its mean hit.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from davinci.slam.likelihood_field import likelihood_field_score, match_score, scan_frame


@njit(cache=True)
def _laser_pose(pose: np.ndarray, offset: np.ndarray, out: np.ndarray) -> np.ndarray:
    cos, sin = math.cos(pose[2]), math.sin(pose[2])
    out[0] = pose[0] + cos * offset[0] - sin * offset[1]
    out[1] = pose[1] + sin * offset[0] + cos * offset[1]
    out[2] = pose[2] + offset[2]
    return out


@njit(cache=True)
def _match_score(
    table,
    tiles,
    lattice,
    pose,
    laser_offset,
    hits,
    directions,
    params,
    laser,
    to_beat,
    order,
    terms,
):
    return match_score(
        scan_frame(table, tiles, lattice, _laser_pose(pose, laser_offset, laser)),
        hits,
        directions,
        int(params[0]),
        int(params[1]),
        params[2],
        to_beat,
        order,
        terms,
    )


BEAM_RUN = 8
"""Neighbouring beams a climb keeps together when it orders them lowest-scoring first. Beam by
beam (a full sort) gives up sooner still, but the windows of beams scored in turn share tiles
and cache lines, and a sort of 176 terms at every move costs more than it saves: runs of 4, 8
and 16 took 0.766, 0.737 and 0.747 ms a climb (davinci.bench.scan_matching), a full sort 0.874."""


@njit(cache=True)
def _lowest_first(terms, run, order):
    """``order`` = the beams in runs of ``run`` neighbours, the runs by ascending sum of terms."""
    beams = terms.shape[0]
    sums = np.zeros((beams + run - 1) // run)
    for beam in range(beams):
        sums[beam // run] += terms[beam]
    index = 0
    for lowest in np.argsort(sums):
        for beam in range(lowest * run, min((lowest + 1) * run, beams)):
            order[index] = beam
            index += 1
    return order


SCORED_POSES = 256
"""Poses a climb remembers having scored (climbs make some 84 scores; beyond, it re-scores)."""


@njit(cache=True)
def _scored_before(pose, scored, count):
    """Whether ``pose`` is, to the bit, one of the first ``count`` rows of ``scored``."""
    for index in range(count):
        if (
            scored[index, 0] == pose[0]
            and scored[index, 1] == pose[1]
            and scored[index, 2] == pose[2]
        ):
            return True
    return False


@njit(cache=True)
def hill_climb(
    table, tiles, lattice, start, laser_offset, hits, directions, params, steps, refinements
):
    """Best pose found from ``start`` and its match score (Grisetti's ScanMatcher::optimize).

    A candidate is scored against the best score so far, and given up as soon as it cannot beat
    it, its beams scored in ascending order of their terms at the pose it is a step from. A
    candidate the climb has scored before (two moves across an earlier one lead back to a pose
    of the earlier round) is not scored again: it scored at most the best of its time, and the
    climb's best only grows. The same climb to the bit as scoring every candidate in full
    (test_match_score).
    """
    laser = np.empty(3)
    beams = hits.shape[0]
    # Per-beam terms: of the current pose, of the round's best candidate, of the one scored.
    current_terms, best_terms, terms = np.empty(beams), np.empty(beams), np.empty(beams)
    current = start.copy()
    current_score = _match_score(
        table,
        tiles,
        lattice,
        current,
        laser_offset,
        hits,
        directions,
        params,
        laser,
        -math.inf,
        np.arange(beams),
        current_terms,
    )
    order = _lowest_first(current_terms, BEAM_RUN, np.empty(beams, np.int64))
    scored = np.empty((SCORED_POSES, 3))
    scored[0] = current
    scored_count = 1
    linear, angular = steps[0], steps[1]
    best_score = -1.0
    refinement = 0
    candidate = np.empty(3)
    best_candidate = current.copy()
    came_back = -1  # the move undoing the last one: it leads to the pose just left, scored lower
    while current_score > best_score or refinement < refinements:
        if best_score >= current_score:
            refinement += 1
            linear *= 0.5
            angular *= 0.5
        best_score = current_score
        best_candidate[:] = current
        taken = -1
        for move in range(6):
            if move == came_back:
                continue
            candidate[:] = current
            axis, sign = move // 2, 1.0 if move % 2 == 0 else -1.0
            candidate[axis] += sign * (angular if axis == 2 else linear)
            if _scored_before(candidate, scored, scored_count):
                continue
            if scored_count < SCORED_POSES:
                scored[scored_count] = candidate
                scored_count += 1
            score = _match_score(
                table,
                tiles,
                lattice,
                candidate,
                laser_offset,
                hits,
                directions,
                params,
                laser,
                current_score,  # a candidate that cannot beat it is given up part-way
                order,
                terms,
            )
            if score > current_score:
                current_score = score
                best_candidate[:] = candidate
                best_terms, terms = terms, best_terms
                taken = move
        current[:] = best_candidate
        if taken >= 0:
            current_terms, best_terms = best_terms, current_terms
            order = _lowest_first(current_terms, BEAM_RUN, order)
        came_back = taken ^ 1 if taken >= 0 else -1
    return current, current_score


@njit(cache=True, nogil=True)
def match_particles(
    tables,
    tiles,
    lattice,
    poses,
    laser_offset,
    hits,
    directions,
    params,
    steps,
    refinements,
    sparse_from,
):
    """Hill-climb every particle against its own map; returns (matched poses, match scores).

    From step halving ``sparse_from`` on (> ``refinements``: never) the climbs score every
    second beam: climbs on all beams up to the halving before, then on every second beam from
    their poses with the steps of halving ``sparse_from``, which is the same as switching the
    beams there (the pose scored again on them, the poses scored before forgotten); the scores
    are then on those beams.
    """
    first = min(sparse_from - 1, refinements)
    poses, scores = _climbs(
        tables, tiles, lattice, poses, laser_offset, hits, directions, params, steps, first
    )
    if sparse_from > refinements:
        return poses, scores
    hits, directions = np.ascontiguousarray(hits[::2]), np.ascontiguousarray(directions[::2])
    steps = steps * 0.5**sparse_from  # powers of 2: the halvings' steps to the bit
    rest = refinements - sparse_from
    return _climbs(
        tables, tiles, lattice, poses, laser_offset, hits, directions, params, steps, rest
    )


@njit(cache=True, nogil=True)
def _climbs(
    tables, tiles, lattice, poses, laser_offset, hits, directions, params, steps, refinements
):
    """hill_climb from each of ``poses`` on its own map: (matched poses, match scores)."""
    count = poses.shape[0]
    matched = np.empty_like(poses)
    scores = np.empty(count)
    for particle in range(count):
        matched[particle], scores[particle] = hill_climb(
            tables[particle],
            tiles,
            lattice,
            poses[particle],
            laser_offset,
            hits,
            directions,
            params,
            steps,
            refinements,
        )
    return matched, scores


@njit(cache=True, nogil=True)
def weigh_particles(tables, tiles, lattice, poses, laser_offset, hits, directions, params):
    """Log-likelihood of the scan for every particle at its pose, without matching."""
    kernel, occupied_above, sigma, likelihood_sigma, null_ll = params
    log_likelihoods = np.empty(poses.shape[0])
    laser = np.empty(3)
    for particle in range(poses.shape[0]):
        log_likelihoods[particle] = likelihood_field_score(
            tables[particle],
            tiles,
            lattice,
            _laser_pose(poses[particle], laser_offset, laser),
            hits,
            directions,
            int(kernel),
            int(occupied_above),
            sigma,
            likelihood_sigma,
            null_ll,
        )[1]
    return log_likelihoods
