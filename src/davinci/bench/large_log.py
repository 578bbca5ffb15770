"""A large log: one robot driving laps of a simulated building for hours (issue 13, point 5).

FastSLAM's cost per scan must not grow with the length of the run, nor its memory beyond the
scans themselves and the selected path (24 bytes a scan): a 20 000-scan run is 2.2 hours of a
robot at 0.4 s a scan. Reported: the seconds per scan at the start and at the end of the run
(wall and CPU, from report.json's ``seconds_per_scan``), and the resident memory of the process
at every tenth of the run, beside the memory the stream of scans takes. `make test` runs a
2 000-scan version (test/slam/test_large_log.py) that checks the same as ratios.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

from davinci.backends import get_backend
from davinci.pipeline.single import MappingResult, run_mapping
from davinci.sim import simulate
from davinci.sim.route import plan_route
from davinci.sim.simulate import SimulationParams
from davinci.sim.worlds import get_world
from davinci.slam.config import SlamConfig
from davinci.slam.scan_clock import SCAN_TIME_WINDOW

WORLD = "office"
SCANS = 20_000
PARTICLES = 5
"""The per-scan cost is proportional to the particles; growth with the run shows at any count."""
CHECKPOINTS = 10
"""Resident memory is sampled at every tenth of the run."""


@dataclass
class LargeRun:
    result: MappingResult
    rss_mib: list[float]
    """Resident memory of this process at each checkpoint of the run, MiB."""
    stream_mib: float
    """What the scans themselves take (ranges and angles, float64)."""
    simulate_seconds: float


def resident_mib() -> float:
    """This process's resident memory now, MiB (Linux /proc)."""
    with open("/proc/self/statm") as statm:
        pages = int(statm.read().split()[1])
    return pages * 4096 / 2**20


def run_large_log(
    scans: int, particles: int, resolution: float = SlamConfig.resolution, seed: int = 1
) -> LargeRun:
    """Simulate ``scans`` scans of laps round WORLD and map them on the local backend in this
    process (one worker), sampling resident memory at each checkpoint."""
    began = time.perf_counter()
    params = SimulationParams()
    lap = plan_route(get_world(WORLD), params.speed, params.max_turn_rate).duration
    laps = math.ceil(scans * params.scan_period / lap) + 1
    stream = simulate(WORLD, seed, laps=laps).stream[:scans]
    simulate_seconds = time.perf_counter() - began
    stream_mib = sum(scan.ranges.nbytes + scan.angles.nbytes for scan in stream) / 2**20
    rss: list[float] = []
    done = 0

    def progress(count: int) -> None:
        nonlocal done
        done += count
        if done % max(scans // CHECKPOINTS, 1) == 0:
            rss.append(resident_mib())

    config = SlamConfig(particles=particles, resolution=resolution, seed=seed)
    result = run_mapping(stream, config, get_backend("local", workers=1), progress)
    return LargeRun(result, rss, stream_mib, simulate_seconds)


def growth(run: LargeRun) -> dict[str, float]:
    """End-over-start ratios of the seconds per scan, and resident memory's growth over the second
    half of the run in MiB per 1000 scans."""
    per_scan = run.result.report["seconds_per_scan"]
    half = len(run.rss_mib) // 2
    scans = run.result.report["scans"]
    return {
        "wall_ratio": per_scan["end"]["wall"] / per_scan["start"]["wall"],
        "cpu_ratio": per_scan["end"]["cpu"] / per_scan["start"]["cpu"],
        "rss_mib_per_1000_scans": (run.rss_mib[-1] - run.rss_mib[half - 1])
        / (scans * (len(run.rss_mib) - half) / len(run.rss_mib))
        * 1000,
    }


def run() -> str:
    run = run_large_log(SCANS, PARTICLES)
    report = run.result.report
    per_scan = report["seconds_per_scan"]
    ratios = growth(run)
    rows = " | ".join(f"{value:.0f}" for value in run.rss_mib)
    return "\n".join(
        [
            "## Large log: 20 000 simulated scans",
            "",
            f"`{WORLD}` world, {SCANS} scans ({SCANS * 0.4 / 3600:.1f} h of driving), "
            f"{PARTICLES} particles, {SlamConfig.resolution} m, local backend, one process "
            f"(simulating took {run.simulate_seconds:.0f} s). Per scan, the mean of the first "
            f"and of the last {SCAN_TIME_WINDOW} scans (`report.json` "
            "`seconds_per_scan`):",
            "",
            "| | start | end | end / start |",
            "|---|---|---|---|",
            f"| wall ms/scan | {1e3 * per_scan['start']['wall']:.1f} | "
            f"{1e3 * per_scan['end']['wall']:.1f} | {ratios['wall_ratio']:.2f} |",
            f"| CPU ms/scan | {1e3 * per_scan['start']['cpu']:.1f} | "
            f"{1e3 * per_scan['end']['cpu']:.1f} | {ratios['cpu_ratio']:.2f} |",
            "",
            f"Resident memory (MiB) at each tenth of the run: {rows}; the scans themselves take "
            f"{run.stream_mib:.0f} MiB; growth over the second half "
            f"{ratios['rss_mib_per_1000_scans']:.2f} MiB per 1000 scans; peak "
            f"{report['peak_rss_mib']:.0f} MiB; {report['resample_count']} resamplings.",
        ]
    )
