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

from davinci.slam.likelihood_field import likelihood_field_score


@njit(cache=True)
def _laser_pose(pose: np.ndarray, offset: np.ndarray, out: np.ndarray) -> np.ndarray:
    cos, sin = math.cos(pose[2]), math.sin(pose[2])
    out[0] = pose[0] + cos * offset[0] - sin * offset[1]
    out[1] = pose[1] + sin * offset[0] + cos * offset[1]
    out[2] = pose[2] + offset[2]
    return out


@njit(cache=True)
def _score(
    table, tiles, lattice, pose, laser_offset, hits, directions, params, laser, to_beat=-math.inf
):
    kernel, occupied_above, sigma, likelihood_sigma, null_ll = params
    return likelihood_field_score(
        table,
        tiles,
        lattice,
        _laser_pose(pose, laser_offset, laser),
        hits,
        directions,
        int(kernel),
        int(occupied_above),
        sigma,
        likelihood_sigma,
        null_ll,
        to_beat,
    )


@njit(cache=True)
def hill_climb(
    table, tiles, lattice, start, laser_offset, hits, directions, params, steps, refinements
):
    """Best pose found from ``start`` and its match score (Grisetti's ScanMatcher::optimize).

    A candidate is scored against the best score so far, and given up as soon as it cannot beat
    it: the same climb to the bit as scoring every candidate in full (test_match_score).
    """
    laser = np.empty(3)
    current = start.copy()
    current_score = _score(
        table, tiles, lattice, current, laser_offset, hits, directions, params, laser
    )[0]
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
            score = _score(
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
            )[0]
            if score > current_score:
                current_score = score
                best_candidate[:] = candidate
                taken = move
        current[:] = best_candidate
        came_back = taken ^ 1 if taken >= 0 else -1
    return current, current_score


@njit(cache=True, nogil=True)
def match_particles(
    tables, tiles, lattice, poses, laser_offset, hits, directions, params, steps, refinements
):
    """Hill-climb every particle against its own map; returns (matched poses, match scores)."""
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
    log_likelihoods = np.empty(poses.shape[0])
    laser = np.empty(3)
    for particle in range(poses.shape[0]):
        log_likelihoods[particle] = _score(
            tables[particle],
            tiles,
            lattice,
            poses[particle],
            laser_offset,
            hits,
            directions,
            params,
            laser,
        )[1]
    return log_likelihoods
