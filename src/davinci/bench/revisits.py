"""How consistent each suite case's ground truth, project path and GMapping path are with the
scans themselves (``davinci.eval.revisits``), from a suite run's output folder.

The semi-real cases' truths are GMapping's own paths; this asks whether they are better paths
than the ones they judge. On the simulated cases, whose truths are exact, the truth must come
out best, and that is the check that the score means something.

``python -m davinci.bench.revisits [--out out/suite] [--cases ...] [--seeds 0,1]``; in
``make bench`` it runs after the suite on the suite's output.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from davinci.bench.suite import (
    BENCH_SEEDS,
    CASES,
    DEFAULT_CACHE,
    DEFAULT_OUT,
    Settings,
    case_data,
    run_gmapping,
)
from davinci.eval.revisits import revisit_score
from davinci.io import open_scan_stream
from davinci.io.trajectory import read_trajectory


def case_rows(out: Path, cases: Sequence[str], seeds: Sequence[int]) -> list[str]:
    """Markdown rows: per case and seed, median / 90th percentile (mm) of truth, ours, GMapping."""
    rows = []
    for name in cases:
        for seed in seeds:
            ours = out / f"{name}-s{seed}" / "trajectory.txt"
            if not ours.is_file():
                continue
            data = case_data(CASES[name], seed, DEFAULT_CACHE)
            stream = open_scan_stream(data.log)
            paths = [read_trajectory(data.truth), read_trajectory(ours)]
            gmapping = run_gmapping(data, seed, Settings(gmapping="off"))
            paths.append(gmapping[1] if gmapping else None)
            cells = []
            for path in paths:
                if path is None:
                    cells.append("-")
                    continue
                score = revisit_score(stream.scans, path, stream.laser_offset, stream.max_range)
                cells.append(f"{1e3 * score.median:.1f} / {1e3 * score.p90:.1f}")
            rows.append(f"| {name} | {seed} | " + " | ".join(cells) + " |")
    return rows


def table(out: Path, cases: Sequence[str], seeds: Sequence[int]) -> str:
    header = [
        "| case | seed | truth mm, median / p90 | project | GMapping |",
        "|---|---|---|---|---|",
    ]
    return "\n".join(header + case_rows(out, cases, seeds))


def run() -> str:
    """The make-bench section, on the suite's output of the same run."""
    return (
        "## Revisit consistency of the suite's paths\n\n"
        "Distance of a scan's return to the nearest return of a scan from another part of the "
        "run (`davinci.eval.revisits`), laid along each path: lower is more consistent.\n\n"
        + table(DEFAULT_OUT, list(CASES), BENCH_SEEDS)
    )


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m davinci.bench.revisits", description=__doc__)
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="a suite run's --out")
    parser.add_argument("--cases", default=",".join(CASES))
    parser.add_argument("--seeds", default=",".join(map(str, BENCH_SEEDS)))
    args = parser.parse_args(argv)
    seeds = [int(seed) for seed in args.seeds.split(",")]
    print(table(args.out, args.cases.split(","), seeds))
    return 0


if __name__ == "__main__":
    sys.exit(main())
