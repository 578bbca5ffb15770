"""Benchmark: FastSLAM on the Intel log, local process pool vs the Hadoop backend.

For 1, 2 and 4 map tasks (100 particles, one pass) it measures the wall time of each backend
and, for Hadoop, the per-job overhead (submission until the first map task runs), the map task
times and the HDFS bytes the job moved (job counters plus the job input we wrote). It writes a
section of docs/benchmarks.md with a cost model fitted to the measured constants::

    T_local(M)  = W * P * S / min(M, cores)
    T_hadoop(M) = J + W * P * S / min(M, cluster cores)

with W seconds per particle per scan, P particles, S scans and J the fixed cost of a job.

``make bench`` runs it through :func:`run` (a throw-away cluster on free loopback ports);
``python -m davinci.bench.hadoop`` runs it alone with options, e.g. on a running cluster
(``--state-dir``). It takes about 15 minutes on two cores.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tqdm import tqdm

from davinci.backends.hadoop import HadoopBackend
from davinci.backends.local import LocalBackend
from davinci.hadoop.cluster import ClusterConfig, free_loopback_ports
from davinci.hadoop.lifecycle import format_cluster, start_cluster, stop_cluster
from davinci.hadoop.status import cluster_status
from davinci.io import ScanStream, open_scan_stream
from davinci.pipeline.single import run_mapping
from davinci.slam.config import SlamConfig

ROOT = Path(__file__).resolve().parents[3]
INTEL_LOG = ROOT.parent / "shared" / "datasets" / "intel" / "intel-raw.clf"


@dataclass
class Run:
    backend: str
    tasks: int
    wall_seconds: float
    job_overhead: float = 0.0
    task_seconds: tuple[float, ...] = ()
    hdfs_bytes: int = 0

    @property
    def mean_task_seconds(self) -> float:
        return sum(self.task_seconds) / len(self.task_seconds) if self.task_seconds else 0.0


def run_local(stream: ScanStream, config: SlamConfig) -> Run:
    began = time.perf_counter()
    result = run_mapping(stream, config, LocalBackend(workers=min(config.tasks, os.cpu_count())))
    tasks = result.report["wall_seconds"]["filter_per_task"]
    return Run("local", config.tasks, time.perf_counter() - began, task_seconds=tuple(tasks))


def run_hadoop(stream: ScanStream, config: SlamConfig, cluster: ClusterConfig) -> Run:
    backend = HadoopBackend(cluster.state_dir)
    began = time.perf_counter()
    run_mapping(stream, config, backend)
    wall = time.perf_counter() - began
    jobs = backend.pass_results
    return Run(
        "hadoop",
        config.tasks,
        wall,
        job_overhead=sum(job.job_overhead for job in jobs) / len(jobs),
        task_seconds=tuple(t["finished"] - t["started"] for job in jobs for t in job.timings),
        hdfs_bytes=sum(
            job.hdfs_bytes_read + job.hdfs_bytes_written + job.input_bytes for job in jobs
        ),
    )


def fit_model(runs: list[Run], particles: int, scans: int) -> dict[str, float]:
    """W from the one-task runs' filter time, J from Hadoop's wall time beyond its compute."""
    single = [r for r in runs if r.tasks == 1]
    per_particle_scan = min(r.mean_task_seconds for r in single) / (particles * scans)
    hadoop = [r for r in runs if r.backend == "hadoop"]
    fixed = sum(r.wall_seconds - max(r.task_seconds) for r in hadoop) / len(hadoop)
    return {
        "W": per_particle_scan,
        "J": fixed,
        "overhead": sum(r.job_overhead for r in hadoop) / len(hadoop),
    }


def break_even_particles(
    model: dict[str, float], scans: int, local_cores: int, nodes: int, cores: int
) -> float:
    """P above which `nodes` machines of `cores` beat one machine of `local_cores`."""
    gain_per_particle = model["W"] * scans * (1 / local_cores - 1 / (nodes * cores))
    return model["J"] / gain_per_particle


def markdown(runs: list[Run], model: dict[str, float], particles: int, scans: int) -> str:
    lines = [
        "## FastSLAM: local process pool vs Hadoop (YARN)",
        "",
        f"Intel log ({scans} scans), {particles} particles, one pass, seed 0; a one-node "
        f"pseudo-distributed cluster on this {os.cpu_count()}-core machine "
        "(`python -m davinci.bench.hadoop`).",
        "",
        "| backend | map tasks | wall s | job overhead s | mean task s | HDFS bytes moved |",
        "| --- | ---: | ---: | ---: | ---: | ---: |",
    ]
    for run in runs:
        overhead = f"{run.job_overhead:.1f}" if run.backend == "hadoop" else "-"
        moved = f"{run.hdfs_bytes:,}" if run.backend == "hadoop" else "-"
        lines.append(
            f"| {run.backend} | {run.tasks} | {run.wall_seconds:.1f} | {overhead} | "
            f"{run.mean_task_seconds:.1f} | {moved} |"
        )
    cores = os.cpu_count() or 1
    lines += [
        "",
        f"Measured constants: W = {model['W'] * 1e3:.3f} ms per particle per scan; fixed cost "
        f"per job J = {model['J']:.1f} s, of which {model['overhead']:.1f} s pass between "
        "submission and the first running map task (client JVMs, ApplicationMaster start, "
        "container launch, Python start-up); the rest is the reduce, output commit and polling.",
        "",
        "Where a multi-node cluster wins: one pass costs `J + W*P*S/(nodes*cores)` on the "
        f"cluster against `W*P*S/{cores}` here, so it pays off once "
        "`P*S > J / (W*(1/local_cores - 1/(nodes*cores)))`. With the constants above, for the "
        f"Intel log ({scans} scans):",
        "",
        "| cluster | break-even particles |",
        "| --- | ---: |",
    ]
    for nodes, node_cores in ((2, 2), (4, 8), (16, 8)):
        break_even = break_even_particles(model, scans, cores, nodes, node_cores)
        lines.append(f"| {nodes} nodes x {node_cores} cores | {break_even:.0f} |")
    lines += [
        "",
        f"Here the one NodeManager shares this machine's {cores} cores, so Hadoop adds no "
        "compute: each row's difference is the fixed job cost J against how the backends "
        f"schedule islands (the local pool runs at most {cores} at once, YARN starts every "
        "map task at once and the cores time-share them). The machine was shared with other "
        "work during the run, so differences of a few seconds are noise. Across nodes J is "
        "paid once per pass while the filter work divides by the cluster's cores: long logs, "
        "large particle sets and many robots' data are where YARN wins; short maps with few "
        "particles stay on the local backend. HDFS bytes are the job counters (bytes the "
        "tasks read and wrote) plus the task records the driver wrote; the scan log itself "
        "is uploaded once and localized to each node per job by YARN, outside the counters.",
    ]
    return "\n".join(lines) + "\n"


def benchmark(
    cluster: ClusterConfig, particles: int, task_counts: list[int], scans: int | None
) -> tuple[list[Run], dict[str, Any], int]:
    stream = open_scan_stream(INTEL_LOG)
    stream = stream[:scans] if scans else stream
    runs = []
    plan = [(backend, tasks) for tasks in task_counts for backend in ("local", "hadoop")]
    for backend, tasks in tqdm(plan, desc="benchmark runs", unit="run"):
        config = SlamConfig(particles=particles, tasks=tasks, passes=1, seed=0)
        runs.append(
            run_local(stream, config) if backend == "local" else run_hadoop(stream, config, cluster)
        )
    return runs, fit_model(runs, particles, len(stream)), len(stream)


def measure(
    particles: int = 100,
    task_counts: tuple[int, ...] = (1, 2, 4),
    scans: int | None = None,
    state_dir: Path | None = None,
) -> str:
    """Run the benchmark on the cluster in ``state_dir`` (else a throw-away one): markdown."""
    with tempfile.TemporaryDirectory(prefix="davinci-bench-hadoop-") as scratch:
        if state_dir:
            cluster, started = ClusterConfig.load(state_dir), False
        else:
            cluster, started = ClusterConfig(Path(scratch), ports=free_loopback_ports()), True
            format_cluster(cluster)
            start_cluster(cluster)
        try:
            if not cluster_status(cluster).ready:
                raise SystemExit(f"the Hadoop cluster in {cluster.state_dir} is not running")
            runs, model, scan_count = benchmark(cluster, particles, list(task_counts), scans)
        finally:
            if started:
                stop_cluster(cluster)
    return markdown(runs, model, particles, scan_count)


def run() -> str:
    """The ``make bench`` entry: Intel, 100 particles, 1, 2 and 4 map tasks."""
    return measure()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m davinci.bench.hadoop", description=__doc__)
    parser.add_argument("--particles", type=int, default=100)
    parser.add_argument("--tasks", type=int, nargs="+", default=[1, 2, 4])
    parser.add_argument("--scans", type=int, help="only the first N scans (default: all)")
    parser.add_argument("--state-dir", type=Path, help="a running cluster to use")
    args = parser.parse_args(argv)
    print(measure(args.particles, tuple(args.tasks), args.scans, args.state_dir))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
