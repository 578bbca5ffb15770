"""The scan-matching proposal: each particle's scan aligned to its own map (GMapping's optimizer).

From the pose drawn from the motion model, a steepest-ascent hill climb over the six moves
(+-x, +-y, +-theta) maximises the likelihood field match score less the motion prior's penalty
for leaving that pose; when no move improves, the steps are halved, ``refinements`` times
(Grisetti et al. 2007, Sec. IV; GMapping lstep/astep/iterations). The matched pose is the mode of
the improved proposal p(x_t | m, z_t, x_{t-1}, u_t), proportional to p(z_t | m, x_t) p(x_t |
x_{t-1}, u_t): the prior keeps a particle where its scan cannot tell (along a bare corridor).
The score is the likelihood field's (davinci.slam.likelihood_field): per beam, the nearest
obstacle seen from free space, measured to its mean hit. Optionally the last halvings are
replaced by a few iteratively reweighted least-squares steps on the same score (irls_refine).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from davinci.slam.likelihood_field import (
    likelihood_field_score,
    log_likelihood_of,
    match_score,
    nearest_mean_hits,
    scan_frame,
)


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
    squared_distances,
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
        squared_distances,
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
def _prior_penalty(pose, start, prior):
    """``prior`` = (w_xy, w_theta) of motion.motion_prior_weights: the penalty for ``pose``."""
    dx, dy, dtheta = pose[0] - start[0], pose[1] - start[1], pose[2] - start[2]
    return prior[0] * (dx * dx + dy * dy) + prior[1] * dtheta * dtheta


@njit(cache=True)
def hill_climb(
    table, tiles, lattice, start, laser_offset, hits, directions, params, steps, refinements, prior
):
    """Best pose found from ``start``, its match score and the scan's log-likelihood there
    (likelihood_field_score's two, to the bit; Grisetti's ScanMatcher::optimize). The climb
    maximises the score less _prior_penalty (``prior`` zeros: the score alone).

    A candidate is scored against the best objective so far plus its own penalty, and given up as
    soon as its score cannot beat that, its beams scored in ascending order of their terms at
    the pose it is a step from. A candidate the climb has scored before (two moves across an
    earlier one lead back to a pose of the earlier round) is not scored again: its objective was
    at most the best of its time, and the climb's best only grows. The same climb to the bit as
    scoring every candidate in full (test_match_score).
    """
    laser = np.empty(3)
    beams = hits.shape[0]
    # Per-beam terms and squared distances: of the current pose, of the round's best
    # candidate, of the one scored.
    current_terms, best_terms, terms = np.empty(beams), np.empty(beams), np.empty(beams)
    current_squares, best_squares, squares = np.empty(beams), np.empty(beams), np.empty(beams)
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
        current_squares,
    )
    order = _lowest_first(current_terms, BEAM_RUN, np.empty(beams, np.int64))
    scored = np.empty((SCORED_POSES, 3))
    scored[0] = current
    scored_count = 1
    linear, angular = steps[0], steps[1]
    # The climb's objective: score - penalty (0 at the start); the score is what it returns.
    current_objective, best_objective = current_score, -math.inf
    refinement = 0
    candidate = np.empty(3)
    best_candidate = current.copy()
    came_back = -1  # the move undoing the last one: it leads to the pose just left, scored lower
    while current_objective > best_objective or refinement < refinements:
        if best_objective >= current_objective:
            refinement += 1
            linear *= 0.5
            angular *= 0.5
        best_objective = current_objective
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
            penalty = _prior_penalty(candidate, start, prior)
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
                current_objective + penalty,  # a score that cannot beat it is given up part-way
                order,
                terms,
                squares,
            )
            if score - penalty > current_objective:
                current_objective, current_score = score - penalty, score
                best_candidate[:] = candidate
                best_terms, terms = terms, best_terms
                best_squares, squares = squares, best_squares
                taken = move
        current[:] = best_candidate
        if taken >= 0:
            current_terms, best_terms = best_terms, current_terms
            current_squares, best_squares = best_squares, current_squares
            order = _lowest_first(current_terms, BEAM_RUN, order)
        came_back = taken ^ 1 if taken >= 0 else -1
    return current, current_score, log_likelihood_of(current_squares, params[3], params[4])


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
    irls_halvings,
    irls_iterations,
    prior,
):
    """Hill-climb every particle against its own map, ``prior`` the motion prior's weights
    (hill_climb); returns (matched poses, match scores, the scan's log-likelihood on ``hits`` at
    the matched poses).

    A particle whose scan matches nothing (score 0: GMapping's minimumScore) keeps its pose from
    ``poses``. From step halving ``sparse_from`` on (> ``refinements``: never) the climbs score
    every second beam: climbs on all beams up to the halving before, then on every second beam
    from their poses with the steps of halving ``sparse_from``, which is the same as switching
    the beams there (the pose scored again on them, the poses scored before forgotten, the
    motion prior's penalty from there); the scores are then on those beams. With
    ``irls_halvings`` > 0 the climbs stop that many halvings short of ``refinements`` and
    irls_refine takes up to ``irls_iterations`` steps from their poses (SlamConfig keeps the two
    options apart). The plain climb's log-likelihoods are its own terms at the pose it ends on;
    after sparse halvings or IRLS steps the poses are weighed again on all of ``hits``.
    """
    climbed = refinements - irls_halvings
    first = min(sparse_from - 1, climbed)
    matched, scores, log_likelihoods = _climbs(
        tables, tiles, lattice, poses, laser_offset, hits, directions, params, steps, first, prior
    )
    if sparse_from <= climbed:
        sparse_hits = np.ascontiguousarray(hits[::2])
        sparse_directions = np.ascontiguousarray(directions[::2])
        steps = steps * 0.5**sparse_from  # powers of 2: the halvings' steps to the bit
        rest = climbed - sparse_from
        matched, scores, _ = _climbs(
            tables,
            tiles,
            lattice,
            matched,
            laser_offset,
            sparse_hits,
            sparse_directions,
            params,
            steps,
            rest,
            prior,
        )
    if irls_halvings > 0:
        for particle in range(matched.shape[0]):
            matched[particle], scores[particle] = irls_refine(
                tables[particle],
                tiles,
                lattice,
                matched[particle],
                laser_offset,
                hits,
                directions,
                params,
                irls_iterations,
            )
    for particle in range(matched.shape[0]):
        if scores[particle] <= 0.0:  # a plain climb that matched nothing has not moved
            matched[particle] = poses[particle]
    if sparse_from <= climbed or irls_halvings > 0:
        log_likelihoods = weigh_particles(
            tables, tiles, lattice, matched, laser_offset, hits, directions, params
        )
    return matched, scores, log_likelihoods


@njit(cache=True, nogil=True)
def _climbs(
    tables, tiles, lattice, poses, laser_offset, hits, directions, params, steps, refinements, prior
):
    """hill_climb from each of ``poses`` on its own map: (matched poses, match scores,
    log-likelihoods there)."""
    count = poses.shape[0]
    matched = np.empty_like(poses)
    scores, log_likelihoods = np.empty(count), np.empty(count)
    for particle in range(count):
        matched[particle], scores[particle], log_likelihoods[particle] = hill_climb(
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
            prior,
        )
    return matched, scores, log_likelihoods


IRLS_MIN_STEP_M = 0.0005
IRLS_MIN_STEP_RAD = math.radians(0.02)
"""irls_refine stops at a step shorter than both, well below the full climb's last steps (1.6
mm, 0.09 deg)."""
IRLS_OVER_RELAXATION = 1.0
"""The multiple of the least-squares step irls_refine tries first (then half of it, and so on).
The plain step maximises a lower bound of the score whose curvature, 1 / sigma per beam, is the
score's at its peak and more than it elsewhere, so it undershoots: from the climb's third
halving, up to 5 steps doubled first reached a mean score of 141.45 on the kernel bench's Intel
states, plain ones 141.33 (the full climb 141.44), but on the suite the doubled steps did worse,
6.42 m summed ATE against 4.63 m (docs/slam.md, "Against GMapping", session 7)."""


@njit(cache=True)
def weighted_procrustes(
    points: np.ndarray, means: np.ndarray, weights: np.ndarray
) -> tuple[float, float, float]:
    """(rotation, tx, ty): the rigid motion R, t minimising sum_i w_i |R p_i + t - m_i|^2.

    Closed form in 2-D (Umeyama 1991 without the scale; Besl & McKay's ICP step, weighted):
    with the weighted centroids p_bar, m_bar and p'_i = p_i - p_bar, m'_i = m_i - m_bar,
    the angle is atan2(sum w (p'_x m'_y - p'_y m'_x), sum w (p'_x m'_x + p'_y m'_y)) and
    t = m_bar - R p_bar. No weight at all: no motion.
    """
    total = weights.sum()
    if total <= 0.0:
        return 0.0, 0.0, 0.0
    point_x = (weights * points[:, 0]).sum() / total
    point_y = (weights * points[:, 1]).sum() / total
    mean_x = (weights * means[:, 0]).sum() / total
    mean_y = (weights * means[:, 1]).sum() / total
    cross = dot = 0.0
    for beam in range(weights.shape[0]):
        px, py = points[beam, 0] - point_x, points[beam, 1] - point_y
        mx, my = means[beam, 0] - mean_x, means[beam, 1] - mean_y
        cross += weights[beam] * (px * my - py * mx)
        dot += weights[beam] * (px * mx + py * my)
    rotation = math.atan2(cross, dot)
    cos, sin = math.cos(rotation), math.sin(rotation)
    return (
        rotation,
        mean_x - (cos * point_x - sin * point_y),
        mean_y - (sin * point_x + cos * point_y),
    )


@njit(cache=True)
def irls_refine(table, tiles, lattice, start, laser_offset, hits, directions, params, iterations):
    """Pose from ``start`` after up to ``iterations`` scored IRLS steps on the match score, and
    its match score (hill_climb's contract: match_score's at the pose, to the bit).

    The score S(x) = sum_i exp(-d_i(x)^2 / sigma) (Probabilistic Robotics Table 6.3's
    likelihood field; d_i from beam i's endpoint p_i to the mean hit m_i of its nearest
    obstacle seen from free space) is stationary where sum_i w_i d_i grad d_i = 0, with
    w_i = exp(-d_i^2 / sigma). With the correspondences m_i and the weights held, that is the
    weighted least-squares problem min sum_i w_i |R p_i + t - m_i|^2, solved in closed form
    (weighted_procrustes); since exp(-u / sigma) is convex in u, its solution raises a lower
    bound of S (the Gauss-Newton / IRLS view of the climb's objective). The rigid motion moves
    the robot pose in the world frame (the laser moves with the robot, so the laser pose moves
    by the same R, t). Each step first tries IRLS_OVER_RELAXATION times the least-squares step
    and is kept only if its score beats the current one, else half of it is tried, and so on:
    the result never scores below ``start``. It stops after ``iterations`` scored candidates
    or at a step shorter than IRLS_MIN_STEP_M and IRLS_MIN_STEP_RAD.
    """
    beams = hits.shape[0]
    kernel, occupied_above, sigma = int(params[0]), int(params[1]), params[2]
    points, means, weights = np.empty((beams, 2)), np.empty((beams, 2)), np.empty(beams)
    laser = np.empty(3)
    current, candidate = start.copy(), start.copy()
    current_score = -math.inf  # the start is always kept: a score is never below 0
    rotation = tx = ty = 0.0
    fraction = IRLS_OVER_RELAXATION
    for _ in range(iterations + 1):  # the start, then up to ``iterations`` candidates
        score = nearest_mean_hits(  # and the correspondences at the candidate, for its step
            scan_frame(table, tiles, lattice, _laser_pose(candidate, laser_offset, laser)),
            hits,
            directions,
            kernel,
            occupied_above,
            sigma,
            points,
            means,
            weights,
        )
        if score > current_score:
            current[:] = candidate
            current_score = score
            rotation, tx, ty = weighted_procrustes(points, means, weights)
            fraction = IRLS_OVER_RELAXATION
        else:  # back off along the same step (its correspondences are the current pose's)
            fraction *= 0.5
        cos, sin = math.cos(rotation), math.sin(rotation)
        step_x = fraction * (cos * current[0] - sin * current[1] + tx - current[0])
        step_y = fraction * (sin * current[0] + cos * current[1] + ty - current[1])
        if math.hypot(step_x, step_y) < IRLS_MIN_STEP_M and abs(fraction * rotation) < (
            IRLS_MIN_STEP_RAD
        ):
            break
        candidate[0] = current[0] + step_x
        candidate[1] = current[1] + step_y
        candidate[2] = current[2] + fraction * rotation
    return current, current_score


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
