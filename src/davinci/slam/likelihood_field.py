"""The likelihood field measurement model (Probabilistic Robotics Table 6.3) on a particle's map.

Table 6.3 scores each beam endpoint by its distance to the nearest obstacle. Instead of a
precomputed distance transform (one per particle map per scan would dominate the run time), the
nearest obstacle is searched in a (2k+1)^2 window around the endpoint, as GMapping does, and an
obstacle only counts if the cell FREE_STEP_CELLS before it along the beam is not occupied (so the
beam really hits its near side, not the inside of a wall, and a beam grazing along a wall does
not match the wall's own cells). The distance is measured to the mean position of the endpoints
that hit the cell, not to its centre. The per-beam terms are:

- match score  s = sum exp(-d^2 / sigma)          (the scan matcher's objective)
- log-likelihood l = sum -d^2 / lsigma, or the z_random floor null / lsigma where no obstacle is
  found (Table 6.3's z_hit * prob(d) + z_random / z_max in log form, bounded below).

The scan matcher keeps each beam's d^2 as it scores, so the matched pose's log-likelihood comes
from the climb's own terms (log_likelihood_of) instead of a second pass over the beams.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from davinci.slam.grid import HIT_COUNT, HIT_OFFSET_SCALE, HIT_X, HIT_Y, LOG_ODDS
from davinci.slam.raycast import beam_returns
from davinci.slam.tiles import cell_start

FREE_STEP_CELLS = 3.5
"""How far before the endpoint (in cells) the "beam came through free space" cell is looked at.
Range noise makes a wall thick towards the robot: a cell in front of it is occupied once one
visit in ten is a short reading (log-odds hit 0.9, miss -0.1). GMapping's sqrt(2) cells looks at
that layer, so only the layer nearest the robot counted, whose mean hit is short of the wall:
matched at their true poses, scans came out 4-11 mm behind (room of 2 cm noise, office, fr079),
and the suite's maps 0.4-1.1 % too small (docs/slam.md, "Why the maps came out small"). 3.5
cells looks past that layer, so the layers behind it count too and the nearest mean wins. A
longer look-back also lets beams that graze a bare wall match the last scans' own hits, which
pull the match back along the wall; since the scan matcher weighs the motion prior, that pull
no longer sets the corridor's error, and 3.5 cells beat 2.5 on the suite (docs/slam.md, "The
look-back again, with the motion prior"). 4.5 cells reaches through thin walls: the office's map
comes out up to 0.45 % too large."""
GIVE_UP_SLACK = 1e-9
"""Per beam: how far below ``to_beat`` a score's bound must be before match_score gives
up, so that floating-point rounding can never make it give up a score that would have won."""


def usable_beams(
    ranges: np.ndarray, angles: np.ndarray, max_range: float, range_cap: float, skip: int
) -> tuple[np.ndarray, np.ndarray]:
    """Laser-frame (x, y) of the endpoints of beams with a return within the cap, every skip+1-th.

    Returns ``(hits, directions)``, both (n, 2): the endpoint and the beam's unit direction.
    """
    keep = beam_returns(ranges, max_range, range_cap)
    keep[np.arange(len(ranges)) % (skip + 1) != 0] = False
    directions = np.stack([np.cos(angles[keep]), np.sin(angles[keep])], axis=1)
    return directions * ranges[keep, None], directions


@njit(cache=True, inline="always")
def scan_frame(
    table: np.ndarray, tiles: np.ndarray, lattice: np.ndarray, laser_pose: np.ndarray
) -> tuple:
    """What _nearest_mean_hit reads of the map and the pose: the map's flat views (one index
    per cell instead of four, which numba checks each for wraparound: ``tiles`` and ``table``
    flat, the table's columns), the laser x, y, cos, sin of its heading, grid origin x, y,
    resolution, width, height, the free-space step back and the hit offsets' scale in metres."""
    resolution = lattice[2]
    return (
        tiles.reshape(-1),
        table.reshape(-1),
        table.shape[1],
        laser_pose[0],
        laser_pose[1],
        math.cos(laser_pose[2]),
        math.sin(laser_pose[2]),
        lattice[0],
        lattice[1],
        resolution,
        int(lattice[3]),
        int(lattice[4]),
        FREE_STEP_CELLS * resolution,
        resolution / HIT_OFFSET_SCALE,
    )


@njit(cache=True, inline="always")
def _nearest_mean_hit(
    frame: tuple,
    hits: np.ndarray,
    directions: np.ndarray,
    beam: int,
    kernel: int,
    occupied_above: int,
) -> tuple[float, float, float, float, float]:
    """(squared distance, endpoint x, y, mean hit x, y): ``beam``'s endpoint in the world and
    the mean hit of the nearest obstacle it hits in the window round it (``frame``:
    scan_frame's); the distance inf and the mean hit the endpoint itself if there is none.

    Inlined (numba IR); the frame comes as scalars, read once per scan, not once per beam.
    """
    cells, table_cells, tile_columns, x, y, cos, sin = frame[:7]
    origin_x, origin_y, resolution, width, height, free_back, hit_scale = frame[7:]
    hx = x + cos * hits[beam, 0] - sin * hits[beam, 1]
    hy = y + sin * hits[beam, 0] + cos * hits[beam, 1]
    dx = cos * directions[beam, 0] - sin * directions[beam, 1]
    dy = sin * directions[beam, 0] + cos * directions[beam, 1]
    hit_column = math.floor((hx - origin_x) / resolution)
    hit_row = math.floor((hy - origin_y) / resolution)
    free_column = math.floor((hx - free_back * dx - origin_x) / resolution) - hit_column
    free_row = math.floor((hy - free_back * dy - origin_y) / resolution) - hit_row
    best, mean_x, mean_y = math.inf, hx, hy
    for row in range(max(hit_row - kernel, 0), min(hit_row + kernel + 1, height)):
        for column in range(max(hit_column - kernel, 0), min(hit_column + kernel + 1, width)):
            cell = cell_start(table_cells, tile_columns, row, column)
            if cells[cell + LOG_ODDS] <= occupied_above:
                continue
            before_row, before_column = row + free_row, column + free_column
            if (
                0 <= before_row < height
                and 0 <= before_column < width
                and cells[
                    cell_start(table_cells, tile_columns, before_row, before_column) + LOG_ODDS
                ]
                > occupied_above
            ):
                continue
            # Distance to the cell's mean hit position, or its centre if it has none.
            cx = origin_x + (column + 0.5) * resolution - hx
            cy = origin_y + (row + 0.5) * resolution - hy
            if cells[cell + HIT_COUNT] > 0:
                cx += cells[cell + HIT_X] * hit_scale
                cy += cells[cell + HIT_Y] * hit_scale
            squared = cx * cx + cy * cy
            if squared < best:
                mean_x, mean_y = hx + cx, hy + cy
            best = min(best, squared)  # apart from the if: no cost where the mean goes unused
    return best, hx, hy, mean_x, mean_y


@njit(cache=True, inline="always")
def _match_term(squared_distance: float, sigma: float) -> float:
    """A beam's term of the match score, exp(-d^2 / sigma); 0 if no obstacle was found."""
    return math.exp(-squared_distance / sigma) if squared_distance < math.inf else 0.0


@njit(cache=True, inline="always")
def _log_likelihood_term(squared_distance: float, likelihood_sigma: float, null: float) -> float:
    """A beam's term of the log-likelihood, -d^2 / lsigma, or null / lsigma if no obstacle."""
    if squared_distance < math.inf:
        return -squared_distance / likelihood_sigma
    return null / likelihood_sigma


@njit(cache=True)
def log_likelihood_of(
    squared_distances: np.ndarray, likelihood_sigma: float, null_log_likelihood: float
) -> float:
    """likelihood_field_score's log-likelihood from each beam's squared distance (inf where no
    obstacle was found), as match_score leaves them: the same sum, to the bit."""
    log_likelihood = 0.0
    for beam in range(squared_distances.shape[0]):
        log_likelihood += _log_likelihood_term(
            squared_distances[beam], likelihood_sigma, null_log_likelihood
        )
    return log_likelihood


@njit(cache=True)
def likelihood_field_score(
    table: np.ndarray,
    tiles: np.ndarray,
    lattice: np.ndarray,
    laser_pose: np.ndarray,
    hits: np.ndarray,
    directions: np.ndarray,
    kernel: int,
    occupied_above: int,
    sigma: float,
    likelihood_sigma: float,
    null_log_likelihood: float,
) -> tuple[float, float, int]:
    """(match score, log-likelihood, beams with an obstacle found) of a scan at ``laser_pose``
    on one particle's map (tile ``table``; ``lattice`` = origin x, y, resolution, width, height)."""
    frame = scan_frame(table, tiles, lattice, laser_pose)
    score = 0.0
    log_likelihood = 0.0
    found_count = 0
    for beam in range(hits.shape[0]):
        best = _nearest_mean_hit(frame, hits, directions, beam, kernel, occupied_above)[0]
        log_likelihood += _log_likelihood_term(best, likelihood_sigma, null_log_likelihood)
        if best < math.inf:
            score += _match_term(best, sigma)
            found_count += 1
    return score, log_likelihood, found_count


@njit(cache=True)
def match_score(
    frame: tuple,
    hits: np.ndarray,
    directions: np.ndarray,
    kernel: int,
    occupied_above: int,
    sigma: float,
    to_beat: float,
    order: np.ndarray,
    terms: np.ndarray,
    squared_distances: np.ndarray,
) -> float:
    """likelihood_field_score's match score of the scan in ``frame`` (scan_frame's: a map and
    a laser pose), or -inf as soon as it cannot exceed ``to_beat``; each beam's term
    exp(-d^2 / sigma) (0 if no obstacle) is left in ``terms``, its d^2 (inf if none) in
    ``squared_distances`` (the beams scored before it was given up).

    A hill climb only needs a candidate's score if it beats the best so far. Each beam adds at
    most 1, so once the terms so far plus the beams left cannot exceed ``to_beat`` the scan is
    given up. The beams are scored in ``order``: those that scored lowest at the pose the
    candidate is a step away from first, so that a candidate that falls behind does so sooner.
    The terms are then summed in beam order: the score is likelihood_field_score's to the bit.
    """
    beams = hits.shape[0]
    # Rounding in a sum of up to n terms <= 1 stays far below this (about n^2 * 1.1e-16).
    give_up_below = to_beat - beams * GIVE_UP_SLACK
    so_far = 0.0
    for index in range(beams):
        beam = order[index]
        best = _nearest_mean_hit(frame, hits, directions, beam, kernel, occupied_above)[0]
        term = _match_term(best, sigma)
        terms[beam] = term
        squared_distances[beam] = best
        so_far += term
        if so_far + (beams - 1 - index) < give_up_below:
            return -math.inf
    score = 0.0
    for beam in range(beams):
        score += terms[beam]
    return score


@njit(cache=True)
def nearest_mean_hits(
    frame: tuple,
    hits: np.ndarray,
    directions: np.ndarray,
    kernel: int,
    occupied_above: int,
    sigma: float,
    points: np.ndarray,
    means: np.ndarray,
    weights: np.ndarray,
) -> float:
    """match_score of the scan in ``frame`` (to the bit, never given up), leaving per beam its
    endpoint in the world in ``points``, the mean hit of its nearest obstacle in ``means``
    (both (n, 2)) and its term exp(-d^2 / sigma) in ``weights``: the correspondences and
    weights of one IRLS step on the score (scan_matcher.irls_refine)."""
    score = 0.0
    for beam in range(hits.shape[0]):
        best, points[beam, 0], points[beam, 1], means[beam, 0], means[beam, 1] = _nearest_mean_hit(
            frame, hits, directions, beam, kernel, occupied_above
        )
        weights[beam] = _match_term(best, sigma)
        score += weights[beam]
    return score
