"""Building a map from a scan stream: the passes, the backend, and the result people look at.

This is the library entry point (the CLI, the DAvinCi server and the HTTP gateway all call
:func:`run_mapping`); it knows nothing about where the tasks run beyond the Backend interface.
"""

from __future__ import annotations

import resource
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from davinci.backends import Backend, PassJob
from davinci.io import ScanStream
from davinci.slam.config import SlamConfig
from davinci.slam.grid import LOG_ODDS_SCALE, GridGeometry
from davinci.slam.mapreduce import next_pass_tasks, pass_windows, plan_first_pass
from davinci.slam.records import decode_record


@dataclass
class MappingResult:
    """The selected particle's smoothed path and map, and how the run went."""

    trajectory: np.ndarray
    """(N, 4) ``timestamp x y theta`` for every scan of the input."""
    log_odds: np.ndarray
    """(H, W) float log-odds of the selected particle's map."""
    geometry: GridGeometry
    report: dict[str, Any]


def peak_rss_mib() -> float:
    """Peak resident memory of this process and of its finished children, MiB (ru_maxrss is KiB)."""
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return max(own, children) / 1024.0


def seconds_per_scan(passes: list[dict[str, Any]]) -> dict[str, dict[str, float]]:
    """Wall and CPU seconds per scan of an island at the start of the run (first pass) and at its
    end (last pass), averaged over the islands (davinci.slam.scan_clock)."""
    return {
        end: {
            kind: float(np.mean([i["seconds_per_scan"][end][kind] for i in p["islands"]]))
            for kind in ("wall", "cpu")
        }
        for end, p in (("start", passes[0]), ("end", passes[-1]))
    }


def run_mapping(
    stream: ScanStream,
    config: SlamConfig,
    backend: Backend,
    progress: Callable[[int], None] | None = None,
) -> MappingResult:
    """Run FastSLAM over ``stream``: ``config.pass_count`` passes of map tasks and a reduce each.

    ``progress`` is called with the number of scans processed, summed over all islands (so a
    full run reports ``len(stream) * island_count`` scans).
    """
    began = time.perf_counter()
    tasks = plan_first_pass(config, len(stream))
    passes = []
    for window in pass_windows(config, len(stream)):
        pass_began = time.perf_counter()
        reduction = backend.run_pass(PassJob(tasks, stream), progress)
        meta, arrays = decode_record(reduction, "reduction")
        passes.append(dict(meta["best"], window=window, seconds=time.perf_counter() - pass_began))
        passes[-1]["islands"] = meta["islands"]
        if not meta["final"]:
            tasks = next_pass_tasks(reduction)
    trajectory = np.column_stack([stream.stamps(), arrays["trajectory"]])
    mapping_seconds = time.perf_counter() - began
    report = {
        "config": config.to_dict(),
        "backend": backend.name,
        "source": stream.source,
        "scans": len(stream),
        "particles": config.particles,
        "map_tasks_per_pass": config.island_count,
        "passes": len(passes),
        "resolution": config.resolution,
        "wall_seconds": {
            "mapping": mapping_seconds,
            "passes": [p["seconds"] for p in passes],
            "filter_per_task": [i["filter_seconds"] for p in passes for i in p["islands"]],
        },
        "seconds_per_scan": seconds_per_scan(passes),
        "resample_count": sum(i["resample_count"] for p in passes for i in p["islands"]),
        "neff_history": [[i["neff_history"] for i in p["islands"]] for p in passes],
        "selected": {k: passes[-1][k] for k in ("island", "particle", "accumulated")},
        "lineages": passes[-1]["islands"][passes[-1]["island"]]["lineages"],
        "odometry_calibration": dict(
            zip(
                ("distance_scale", "turn_scale", "heading_drift_rad_per_m"),
                passes[-1]["islands"][passes[-1]["island"]]["odometry_calibration"],
                strict=True,
            )
        ),
        "peak_rss_mib": peak_rss_mib(),
    }
    return MappingResult(
        trajectory=trajectory,
        log_odds=arrays["map"].astype(np.float64) / LOG_ODDS_SCALE,
        geometry=GridGeometry.from_list(arrays["geometry"]),
        report=report,
    )
