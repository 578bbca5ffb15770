"""FastSLAM on the Intel log: wall time, scans/s, real-time factor, peak RSS and accuracy.

Each configuration runs in a fresh `davinci map` process, so peak RSS (the report's peak of the
process and its map task workers) belongs to that run alone. CPU seconds (the run's processes
together) are printed beside wall time: the machine may be shared, and wall time then says more
about the neighbours than about the engine.
"""

from __future__ import annotations

import contextlib
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from davinci.eval import ate_rmse, load_relations, relation_errors
from davinci.io.trajectory import read_trajectory

DATASETS = Path(__file__).resolve().parents[4] / "shared" / "datasets" / "intel"
INTEL_LOG = DATASETS / "intel-raw.clf"
SEEDS_30 = range(10)
RUNS = [
    ("rbpf", 1, 0, 0),
    *(("rbpf", 30, seed, 0) for seed in SEEDS_30),
    ("rbpf", 30, 0, 1),
    ("rbpf", 100, 0, 0),
    ("rbpf", 100, 0, 1),
    ("faithful", 1, 0, 0),
    ("faithful", 30, 0, 0),
    ("faithful", 100, 0, 0),
]
"""(mode, particles, seed, beam skip): 30 particles with ten seeds (the accuracy claim is per
seed, and the ATE varies from seed to seed), and the faster matching on every second beam."""
ATE_TARGET = 0.12
RESOLUTION = 0.05
TARGETS = "30 particles <= 25 s, 100 particles <= 85 s, peak RSS <= 512 MiB at 100 particles"


MEMORY_POLL_SECONDS = 0.2


def process_tree(pid: int) -> list[int]:
    """``pid`` and all its descendants (from /proc/<pid>/task/*/children)."""
    tree, pending = [], [pid]
    while pending:
        current = pending.pop()
        tree.append(current)
        for task in Path(f"/proc/{current}/task").glob("*/children"):
            try:
                pending.extend(int(child) for child in task.read_text().split())
            except OSError:
                continue
    return tree


def total_pss_mib(pid: int) -> float:
    """Proportional set size of a process tree, MiB: shared pages (forked workers share the
    parent's) counted once in total, unlike a sum of RSS."""
    total_kib = 0
    for member in process_tree(pid):
        try:
            rollup = Path(f"/proc/{member}/smaps_rollup").read_text()
        except OSError:
            continue
        for line in rollup.splitlines():
            if line.startswith("Pss:"):
                total_kib += int(line.split()[1])
    return total_kib / 1024.0


def run_watching_memory(command: list[str], output: Path | None = None) -> float:
    """Run ``command`` to completion; return the peak total PSS of its process tree, MiB.

    ``output``: a file for the command's stdout and stderr (default: this process's)."""
    peak = 0.0
    with open(output, "w") if output else contextlib.nullcontext() as sink:
        process = subprocess.Popen(command, stdout=sink, stderr=sink)
        while process.poll() is None:
            peak = max(peak, total_pss_mib(process.pid))
            time.sleep(MEMORY_POLL_SECONDS)
    if process.returncode:
        raise subprocess.CalledProcessError(process.returncode, command)
    return peak


def children_cpu_seconds() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def davinci_command(*arguments: str) -> list[str]:
    """A ``davinci`` command line run by this interpreter (no console script needed)."""
    return [
        sys.executable,
        "-c",
        "from davinci.cli import main; raise SystemExit(main())",
        *arguments,
    ]


def run_measured(command: list[str], output: Path | None = None) -> dict[str, float]:
    """Run ``command``: its wall seconds, the CPU seconds of its process tree and the peak total
    PSS (MiB) of that tree (``output``: see :func:`run_watching_memory`)."""
    cpu_before = children_cpu_seconds()
    began = time.perf_counter()
    total_memory = run_watching_memory(command, output)
    return {
        "wall": time.perf_counter() - began,
        "cpu": children_cpu_seconds() - cpu_before,
        "total_memory": total_memory,
    }


def run_one(mode: str, particles: int, seed: int, skip: int, out: Path) -> dict[str, float]:
    load = os.getloadavg()[0]
    measured = run_measured(
        davinci_command(
            "map",
            str(INTEL_LOG),
            "-o",
            str(out),
            "--mode",
            mode,
            "--particles",
            str(particles),
            "--resolution",
            str(RESOLUTION),
            "--seed",
            str(seed),
            "--beam-skip",
            str(skip),
        )
    )
    wall = measured["wall"]
    report = json.loads((out / "report.json").read_text())
    trajectory = read_trajectory(out / "trajectory.txt")
    relations = relation_errors(trajectory, load_relations(DATASETS / "intel.relations"))
    ate = ate_rmse(trajectory, read_trajectory(DATASETS / "intel-reference.txt"))
    duration = trajectory[-1, 0] - trajectory[0, 0]
    return {
        **measured,
        "load": load,
        "mapping": report["wall_seconds"]["mapping"],
        "scans_per_s": report["scans"] / report["wall_seconds"]["mapping"],
        "realtime": duration / wall,
        "rss": report["peak_rss_mib"],
        "trans": relations.trans_mean,
        "rot": relations.rot_mean_deg,
        "ate": ate.rmse,
        "resamples": report["resample_count"],
    }


def seed_spread(ates: list[float]) -> str:
    """One line on how the 30-particle ATE spreads over the seeds."""
    ordered = sorted(ates)
    passing = sum(ate <= ATE_TARGET for ate in ordered)
    return (
        f"30 particles over seeds {SEEDS_30.start}-{SEEDS_30.stop - 1}: ATE median "
        f"{statistics.median(ordered):.3f} m, range {ordered[0]:.3f}-{ordered[-1]:.3f} m, "
        f"{passing} of {len(ordered)} seeds <= {ATE_TARGET} m."
    )


def run() -> str:
    rows, ates_30 = [], []
    with tempfile.TemporaryDirectory() as scratch:
        for mode, particles, seed, skip in RUNS:
            out = Path(scratch) / f"{mode}-{particles}-{seed}-{skip}"
            figures = run_one(mode, particles, seed, skip, out)
            print(mode, particles, seed, skip, figures, flush=True)
            if (mode, particles, skip) == ("rbpf", 30, 0):
                ates_30.append(figures["ate"])
            rows.append(
                f"| {mode} | {particles} | {seed} | {skip} | "
                f"{figures['wall']:.1f} | {figures['cpu']:.1f} | "
                f"{figures['load']:.1f} | {figures['mapping']:.1f} | "
                f"{figures['scans_per_s']:.1f} | {figures['realtime']:.0f}x | "
                f"{figures['rss']:.0f} | {figures['total_memory']:.0f} | "
                f"{figures['trans']:.3f} | {figures['rot']:.2f} | "
                f"{figures['ate']:.3f} | {figures['resamples']} |"
            )
    table = "\n".join(
        [
            "| mode | particles | seed | beam skip | wall s | CPU s | load | mapping s | scans/s "
            "| real time | peak RSS MiB | peak total MiB | trans m | rot deg | ATE m | resamples |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
            *rows,
        ]
    )
    return (
        "## FastSLAM on Intel (910 scans, 2650 s of log)\n\n"
        f"`davinci map intel-raw.clf --resolution {RESOLUTION} --seed S --beam-skip B`, local "
        "backend, default one map task whose particles the 2 cores share as threads (rbpf) / one "
        "per particle on 2 worker processes (faithful), one pass. Wall time includes process "
        "start, log parsing and writing the outputs; "
        "CPU s is user + system time of the run's processes; load is the 1-minute load average "
        "when the run started (2 cores: above 2 means other jobs shared them); peak RSS is the "
        "largest single process (the parent or one map task worker), peak total the largest sum "
        "of proportional set sizes of all the run's processes (sampled every "
        f"{MEMORY_POLL_SECONDS} s). Accuracy on the 92 Kümmerle relations and ATE against "
        "intel-reference.txt (GMapping: 0.027-0.033 m, 0.50-0.58 deg, ATE 0.07-0.11 m with 30 "
        f"particles; 50 s / 167 s). Targets: {TARGETS}.\n\n"
        f"{table}\n\n{seed_spread(ates_30)} See docs/slam.md for where the time goes."
    )
