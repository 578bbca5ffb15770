"""The scan matcher's kernel on fixed Intel states (issue 13, point 4: where the CPU time goes).

FastSLAM runs 30 particles over the first scans of Intel; at a few scans the island's maps and
the next scan's motion samples are kept, and ``match_particles`` is timed on them
(``time.process_time``, the best of REPEATS, one thread), and so is one complete score of the
scan per particle (``weigh_particles``, repeated so that the maps are as warm in the caches as
in a climb). GMapping's climb makes some 94 scores per particle and scan (84 after the pose just
left is no longer scored again, some 78 once no pose is scored twice); the matcher gives up
part-way on most of them.
"""

from __future__ import annotations

import copy
import time

import numpy as np

from davinci.bench.slam import INTEL_LOG
from davinci.io import open_scan_stream
from davinci.slam.config import SlamConfig
from davinci.slam.island import Island, IslandFilter
from davinci.slam.likelihood_field import usable_beams
from davinci.slam.motion import odometry_deltas
from davinci.slam.scan_matcher import match_particles, weigh_particles
from davinci.slam.tiles import HIGH_WATER

PARTICLES = 30
STATES_AT = (100, 200, 300, 400)
"""Scans after which the island's state is kept (Intel's first loop)."""
REPEATS = 10


def kept_states(particles: int = PARTICLES, states_at: tuple[int, ...] = STATES_AT) -> list:
    """``match_particles`` arguments for the scan after each of ``states_at`` (copies)."""
    scans = open_scan_stream(INTEL_LOG)
    config = SlamConfig(particles=particles, resolution=0.05, seed=0)
    island = Island.starting_at(scans[0].odom_pose, particles)
    mapper = IslandFilter(
        island, config, scans.max_range, scans.laser_offset, np.random.default_rng(0)
    )
    states = []
    for index in range(max(states_at) + 1):
        mapper.process(scans[index])
        if index in states_at:
            scan = scans[index + 1]
            # The start poses as the next process() would draw them (on a copy of its rng).
            odometry = odometry_deltas(island.last_odom, scan.odom_pose)
            applied, starts = mapper.sample_motion(odometry, copy.deepcopy(mapper.rng))
            hits, directions = usable_beams(
                scan.ranges, scan.angles, scans.max_range, config.range_cap, config.beam_skip
            )
            states.append(
                (
                    island.maps.tables.copy(),
                    island.maps.tiles[: island.maps.pool[HIGH_WATER]].copy(),  # the tiles in use
                    np.array(island.geometry.to_list()),
                    starts,
                    mapper.laser_offset,
                    hits,
                    directions,
                    mapper.match_params,
                    mapper.steps,
                    config.refinements,
                    config.sparse_from,
                    config.irls_halvings,
                    config.irls_iterations,
                    mapper.motion_prior(applied),
                )
            )
    return states


def best_seconds(run, repeats: int = REPEATS) -> float:
    """The least CPU time of ``repeats`` calls of ``run`` (after one to compile and warm)."""
    run()
    times = []
    for _ in range(repeats):
        began = time.process_time()
        run()
        times.append(time.process_time() - began)
    return min(times)


def run() -> str:
    states = kept_states()
    climbs = full = 0.0
    for state in states:
        climbs += best_seconds(lambda state=state: match_particles(*state))
        # One complete score per particle, repeated: on maps as warm in the caches as a climb's.
        full += best_seconds(lambda state=state: weigh_particles(*state[:8]), REPEATS * 4)
    beams = sum(len(state[5]) for state in states) / len(states)
    return "\n".join(
        [
            "## Scan matcher kernel",
            "",
            f"`match_particles` for {PARTICLES} particles on the Intel scans after"
            f" {', '.join(str(at) for at in STATES_AT)} (FastSLAM's maps and motion samples there;"
            f" {beams:.0f} beams a scan; one thread, best of {REPEATS};"
            " `python -m davinci.bench.scan_matching`): "
            f"**{1e3 * climbs / (PARTICLES * len(states)):.3f} ms per climb**; a complete"
            f" likelihood field score of the scan {1e6 * full / (PARTICLES * len(states)):.1f} us,"
            f" so a climb costs {climbs / full:.1f} of them.",
        ]
    )


if __name__ == "__main__":
    print(run())
