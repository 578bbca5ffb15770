"""FastSLAM on the Intel log: wall time, scans/s, real-time factor, peak RSS and accuracy, and
the speed against GMapping's measured side by side in the same run.

Each configuration runs in a fresh `davinci map` process, so peak RSS (the report's peak of the
process and its map task workers) belongs to that run alone. CPU seconds (the run's processes
together) are printed beside wall time: the machine may be shared, and wall time then says more
about the neighbours than about the engine. The GMapping baseline (../shared/tools/
gmapping-baseline, davinci.bench.gmapping) runs right before the project's run with the same
particles, on the same log and cell size, every scan processed: its ratios are what the speed
targets (issue 13) are stated in, since these machines drift. The two alternate SPEED_REPEATS
times and each is judged by its best run; every run also records the time the hypervisor took
from the machine's CPUs while it ran (steal), which the load average does not show.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from davinci.bench import gmapping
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
SPEED_PARTICLES = (30, 100)
"""The seed-0 runs (every beam) that GMapping runs beside."""
SPEED_REPEATS = 2
"""GMapping and the project alternate this many times at each of SPEED_PARTICLES: a neighbour's
burst then slows one run of each, not the one run a ratio rests on."""
WALL_RATIO_TARGET = 0.2
CPU_RATIO_TARGET = 0.35
MEMORY_TARGET_MIB = 512
TARGETS = (
    f"wall time <= {WALL_RATIO_TARGET} and CPU time <= {CPU_RATIO_TARGET} of GMapping's at "
    f"{' and '.join(map(str, SPEED_PARTICLES))} particles, peak RSS <= {MEMORY_TARGET_MIB} MiB "
    f"at {SPEED_PARTICLES[-1]} particles"
)
CACHE = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "davinci"
"""Where the GMapping baseline is built (once per version of its source)."""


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


def stolen_seconds(stat: Path = Path("/proc/stat")) -> float:
    """CPU seconds the hypervisor has taken from this machine's CPUs since boot (the steal
    column of /proc/stat's "cpu" line, all CPUs summed); NaN where there is no such file."""
    try:
        fields = stat.read_text().split("\n", 1)[0].split()
    except OSError:
        return math.nan
    if len(fields) < 9 or fields[0] != "cpu":
        raise ValueError(f"{stat}: no steal column in its first line {' '.join(fields)!r}")
    return int(fields[8]) / os.sysconf("SC_CLK_TCK")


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
    """Run ``command``: its wall seconds, the CPU seconds of its process tree, the peak total
    PSS (MiB) of that tree (``output``: see :func:`run_watching_memory`) and the CPU seconds
    stolen from the machine meanwhile."""
    cpu_before, stolen_before = children_cpu_seconds(), stolen_seconds()
    began = time.perf_counter()
    total_memory = run_watching_memory(command, output)
    return {
        "wall": time.perf_counter() - began,
        "cpu": children_cpu_seconds() - cpu_before,
        "total_memory": total_memory,
        "stolen": stolen_seconds() - stolen_before,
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
    duration = trajectory[-1, 0] - trajectory[0, 0]
    return {
        **measured,
        **accuracy(trajectory),
        "load": load,
        "mapping": report["wall_seconds"]["mapping"],
        "scans_per_s": report["scans"] / report["wall_seconds"]["mapping"],
        "realtime": duration / wall,
        "rss": report["peak_rss_mib"],
        "resamples": report["resample_count"],
    }


def accuracy(trajectory) -> dict[str, float]:
    """Relation errors (Kümmerle's 92 Intel relations) and ATE against intel-reference.txt."""
    relations = relation_errors(trajectory, load_relations(DATASETS / "intel.relations"))
    ate = ate_rmse(trajectory, read_trajectory(DATASETS / "intel-reference.txt"))
    return {"trans": relations.trans_mean, "rot": relations.rot_mean_deg, "ate": ate.rmse}


def run_gmapping(binary: Path, particles: int, out: Path) -> dict[str, float]:
    """The GMapping baseline on Intel at RESOLUTION, seed 0: wall, CPU, peak and accuracy."""
    load = os.getloadavg()[0]
    path = out / "gmapping.txt"
    out.mkdir(parents=True, exist_ok=True)
    measured = run_measured(
        gmapping.gmapping_command(binary, INTEL_LOG, path, particles, RESOLUTION, 0),
        out / "gmapping.log",  # a few lines a scan
    )
    return {**measured, **accuracy(read_trajectory(path)), "load": load}


def best_run(runs: list[dict[str, float]]) -> dict[str, float]:
    """The first of ``runs`` (the same run repeated) with the least wall and the least CPU time
    of them all, and each run's wall, CPU and stolen seconds listed under "wall_runs",
    "cpu_runs" and "stolen_runs" (how far a machine's runs spread says what a ratio is worth)."""
    return {
        **runs[0],
        "wall": min(run["wall"] for run in runs),
        "cpu": min(run["cpu"] for run in runs),
        "wall_runs": [run["wall"] for run in runs],
        "cpu_runs": [run["cpu"] for run in runs],
        "stolen_runs": [run["stolen"] for run in runs],
    }


def side_by_side(
    binary: Path, particles: int, scratch: Path
) -> tuple[dict[str, float], dict[str, float]]:
    """(ours, GMapping's): best_run of SPEED_REPEATS alternating runs of each on Intel, seed 0,
    every beam, GMapping first."""
    ours, theirs = [], []
    for repeat in range(SPEED_REPEATS):
        theirs.append(run_gmapping(binary, particles, scratch / f"gmapping-{particles}-{repeat}"))
        print("gmapping", particles, theirs[-1], flush=True)
        ours.append(run_one("rbpf", particles, 0, 0, scratch / f"rbpf-{particles}-0-0-{repeat}"))
        print("rbpf", particles, 0, 0, ours[-1], flush=True)
    return best_run(ours), best_run(theirs)


def speed_rows(particles: int, ours: dict[str, float], theirs: dict[str, float]) -> str:
    """One particle count's line of the side-by-side table (best_run's figures), ratios
    against the targets."""
    wall, cpu = ours["wall"] / theirs["wall"], ours["cpu"] / theirs["cpu"]
    verdict = "met" if wall <= WALL_RATIO_TARGET and cpu <= CPU_RATIO_TARGET else "not met"
    if particles == SPEED_PARTICLES[-1] and ours["rss"] > MEMORY_TARGET_MIB:
        verdict = "not met (memory)"
    return (
        f"| {particles} | {ours['wall']:.1f} / {theirs['wall']:.1f} | "
        f"{ours['cpu']:.1f} / {theirs['cpu']:.1f} | "
        f"**{wall:.2f}** | **{cpu:.2f}** | "
        f"{ours['rss']:.0f} / {ours['total_memory']:.0f} / {theirs['total_memory']:.0f} | "
        f"{ours['trans']:.3f} / {theirs['trans']:.3f} | {ours['rot']:.2f} / {theirs['rot']:.2f} | "
        f"{ours['ate']:.3f} / {theirs['ate']:.3f} | {theirs['load']:.1f}, {ours['load']:.1f} | "
        f"{_listed(theirs['stolen_runs'])} / {_listed(ours['stolen_runs'])} | "
        f"{_runs(theirs)} / {_runs(ours)} | {verdict} |"
    )


def _listed(seconds: list[float]) -> str:
    return ", ".join(f"{value:.1f}" for value in seconds)


def _runs(figures: dict[str, float]) -> str:
    """Every run's wall and CPU seconds, as "wall/CPU" in the order they ran."""
    return ", ".join(
        f"{wall:.1f}/{cpu:.1f}"
        for wall, cpu in zip(figures["wall_runs"], figures["cpu_runs"], strict=True)
    )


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
    rows, ates_30, speed = [], [], []
    binary = gmapping.build(CACHE)
    with tempfile.TemporaryDirectory() as scratch:
        for mode, particles, seed, skip in RUNS:
            if (mode, seed, skip) == ("rbpf", 0, 0) and particles in SPEED_PARTICLES:
                figures, theirs = side_by_side(binary, particles, Path(scratch))
                speed.append(speed_rows(particles, figures, theirs))
            else:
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
    speed_table = "\n".join(
        [
            "| particles | wall s, ours / GMapping | CPU s, ours / GMapping | wall ratio "
            "| CPU ratio | peak MiB, ours RSS / ours total / GMapping | trans m, ours / GMapping "
            "| rot deg, ours / GMapping | ATE m, ours / GMapping | load at start, GMapping, ours "
            "| stolen CPU s per run, GMapping / ours "
            "| every run's wall/CPU s, GMapping / ours | targets |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
            *speed,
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
        f"particles). Targets: {TARGETS}.\n\n"
        f"{table}\n\n{seed_spread(ates_30)} See docs/slam.md for where the time goes.\n\n"
        "Speed against GMapping, side by side: the baseline's `gmapping_carmen` (single-threaded, "
        f"every scan, {RESOLUTION} m, seed 0) and the project's seed-0 run with the same "
        f"particles, alternating {SPEED_REPEATS} times (GMapping first), both measured the same "
        "way (wall, CPU of the process tree, peak total PSS); each system's least wall and least "
        "CPU time of its runs. Ratios are ours / GMapping's; wall ratios mean something only "
        "when the load at both starts is below 2 (2 cores), and either ratio only when little "
        "CPU time was stolen (a virtual machine's steal: the hypervisor running other guests on "
        "the same cores, which slows both systems' runs, but not always evenly). Every run is "
        "listed too: on a shared host the same two-threaded run's CPU time can rise by half "
        "with nothing stolen, and the spread says what one ratio is worth.\n\n"
        f"{speed_table}"
    )
