"""What a map job runs: FastSLAM over the selected bags, written as ``davinci map`` writes it."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from davinci.backends import Backend
from davinci.io import ScanStream
from davinci.pipeline.outputs import write_outputs
from davinci.pipeline.single import run_mapping
from davinci.slam.config import SlamConfig


def build_map_files(
    stream: ScanStream,
    settings: dict[str, Any],
    backend: Backend,
    outdir: Path,
    progress: Callable[[float, str], None],
) -> None:
    """Run FastSLAM on ``stream`` with a job's ``settings``; write the map files to ``outdir``."""
    config = SlamConfig.from_dict(settings)
    total = len(stream) * config.island_count
    done = 0

    def scans_processed(count: int) -> None:
        nonlocal done
        done += count
        progress(0.95 * done / total, f"FastSLAM: {done}/{total} particle-island scans")

    result = run_mapping(stream, config, backend, scans_processed)
    progress(0.97, "writing map files")
    write_outputs(outdir, result)
