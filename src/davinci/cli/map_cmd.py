"""``davinci map INPUT -o OUTDIR``: build an occupancy-grid map with FastSLAM."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass

from tqdm import tqdm

from davinci.backends import BACKENDS, get_backend
from davinci.io import ScanStream, open_scan_stream
from davinci.maps import read_map_server
from davinci.pipeline.outputs import write_outputs, write_team_outputs
from davinci.pipeline.single import MappingResult, run_mapping
from davinci.pipeline.team import TeamResult, run_team_mapping, scans_to_filter
from davinci.slam.config import MODES, SlamConfig

MIN_MAP_SIDE_M = 5.0
"""A fixed map smaller than a room is a mistake (cells taken for metres), not a request."""


@dataclass(frozen=True)
class MapSize:
    """``--size``: ``WxH`` cells, or ``WxHm`` metres."""

    width: float
    height: float
    metres: bool
    text: str

    def cells(self, resolution: float) -> tuple[int, int]:
        """The size in cells at ``resolution``; a side under MIN_MAP_SIDE_M is refused."""
        if self.metres:
            width, height = (round(side / resolution) for side in (self.width, self.height))
        else:
            width, height = int(self.width), int(self.height)
        if min(width, height) * resolution < MIN_MAP_SIDE_M:
            unit = "metres" if self.metres else "cells"
            raise ValueError(
                f"--size {self.text} ({unit}) is a {width * resolution:.2f} m x "
                f"{height * resolution:.2f} m map at {resolution} m/cell, under the "
                f"{MIN_MAP_SIDE_M:.0f} m minimum side; give cells (WxH, e.g. "
                f"{round(20 / resolution)}x{round(20 / resolution)}), metres (WxHm, e.g. 20x20m) "
                "or auto"
            )
        return width, height


def parse_size(text: str) -> MapSize | None:
    """``WxH`` in cells, ``WxHm`` in metres, or ``auto`` (None: the map grows with the data)."""
    if text == "auto":
        return None
    lowered = text.lower()
    metres = lowered.endswith("m")
    try:
        width, height = (
            (float if metres else int)(part) for part in lowered.removesuffix("m").split("x")
        )
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"size must be WxH in cells, WxHm in metres or 'auto', got {text!r}"
        ) from None
    if width <= 0 or height <= 0:
        raise argparse.ArgumentTypeError(f"size must be positive, got {text!r}")
    return MapSize(width, height, metres, text)


def register(subparsers: argparse._SubParsersAction) -> None:
    defaults = SlamConfig()
    parser = subparsers.add_parser(
        "map",
        help="build an occupancy-grid map from a log or bag (FastSLAM)",
        description="Grid-based FastSLAM as map tasks and a reduce: writes map.yaml + map.pgm "
        "(map_server), map.png, trajectory.txt (every scan) and report.json into OUTDIR. Several "
        "inputs (or a bag of several robots) are a team: each robot is mapped on its own, then "
        "all are registered into one map and refined together (no start poses needed); "
        "trajectory.txt then gives every robot's poses in that map's frame.",
    )
    parser.add_argument(
        "inputs",
        nargs="+",
        metavar="input",
        help="CARMEN log (.clf/.log[.gz]) or ROS bag (.bag), one robot each unless a bag holds "
        "several; hdfs:// with --backend hadoop",
    )
    parser.add_argument("-o", "--output", required=True, metavar="OUTDIR")
    parser.add_argument("--robot", help="robot whose scans to read (bags with several robots)")
    parser.add_argument(
        "--base-map",
        metavar="MAP_YAML",
        help="a map (map_server YAML) that the inputs refine: they are placed in it without a "
        "hint, and cells they do not see keep their values",
    )
    parser.add_argument("--particles", type=int, default=defaults.particles)
    parser.add_argument("--tasks", type=int, default=defaults.tasks, help="map tasks per pass")
    parser.add_argument("--passes", type=int, default=defaults.passes)
    parser.add_argument("--mode", choices=MODES, default=defaults.mode)
    parser.add_argument("--resolution", type=float, default=defaults.resolution, help="m/cell")
    parser.add_argument(
        "--size",
        type=parse_size,
        default=None,
        help=f"WxH cells, WxHm metres, or auto (default: grows with the data); each side at "
        f"least {MIN_MAP_SIDE_M:.0f} m",
    )
    parser.add_argument("--seed", type=int, default=defaults.seed)
    parser.add_argument("--backend", choices=sorted(BACKENDS), default="local")
    parser.add_argument("--workers", type=int, help="local backend: processes (default: cores)")
    parser.add_argument("--no-scan-matching", action="store_true", help="odometry proposal only")
    parser.add_argument(
        "--no-odometry-calibration",
        action="store_true",
        help="take the odometry's distance and turn scale and heading drift as reported instead "
        "of learning them from the scan-matched motion",
    )
    parser.add_argument(
        "--odometry-noise",
        type=float,
        nargs=4,
        default=defaults.alphas,
        metavar=("A1", "A2", "A3", "A4"),
        help="motion model variances (Probabilistic Robotics Table 5.6): rot<-rot, rot<-trans, "
        "trans<-trans, trans<-rot (default %(default)s)",
    )
    parser.add_argument(
        "--beam-skip",
        type=int,
        default=defaults.beam_skip,
        help="beams skipped between two scored while scan matching (faster; weights use all)",
    )
    parser.add_argument(
        "--sparse-halvings",
        type=int,
        default=defaults.sparse_halvings,
        help="the scan matcher's last this many step halvings score every second beam "
        "(default %(default)s)",
    )
    parser.add_argument(
        "--motion-prior-gain",
        type=float,
        default=defaults.motion_prior_gain,
        help="how much the scan matcher weighs the motion model against the scan (0: the scan "
        "alone, as GMapping; default %(default)s)",
    )
    parser.add_argument(
        "--irls-halvings",
        type=int,
        default=defaults.irls_halvings,
        help="the scan matcher's last this many step halvings replaced by IRLS steps "
        "(weighted Procrustes on the match score; default %(default)s)",
    )
    parser.add_argument(
        "--irls-iterations",
        type=int,
        default=defaults.irls_iterations,
        help="at most this many candidate poses scored by the IRLS steps (default %(default)s)",
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    try:
        config = SlamConfig(
            mode=args.mode,
            particles=args.particles,
            tasks=args.tasks,
            passes=args.passes,
            seed=args.seed,
            resolution=args.resolution,
            size=args.size.cells(args.resolution) if args.size else None,
            scan_matching=not args.no_scan_matching,
            odometry_calibration=not args.no_odometry_calibration,
            beam_skip=args.beam_skip,
            sparse_halvings=args.sparse_halvings,
            irls_halvings=args.irls_halvings,
            irls_iterations=args.irls_iterations,
            motion_prior_gain=args.motion_prior_gain,
            alphas=tuple(args.odometry_noise),
        )
    except ValueError as error:
        print(f"davinci map: {error}", file=sys.stderr)
        return 2
    options = {"workers": args.workers} if args.backend == "local" else {}
    try:
        backend = get_backend(args.backend, **options)
        if hasattr(backend, "on_application"):  # hadoop: say where each pass's job runs
            backend.on_application = announce_application
        began = time.perf_counter()
        # A backend may read inputs from elsewhere too (hadoop: hdfs:// URLs).
        streams = open_batches(args.inputs, args.robot, getattr(backend, "open_input", None))
        base_map = read_map_server(args.base_map) if args.base_map else None
        load_seconds = time.perf_counter() - began
        total = scans_to_filter(streams, config, base_map is not None)
        with tqdm(total=total, unit="scan", desc="FastSLAM", smoothing=0.05) as bar:
            if len(streams) == 1 and base_map is None:
                result = run_mapping(streams[0], config, backend, progress=bar.update)
            else:
                result = run_team_mapping(
                    streams, config, backend, base_map=base_map, progress=bar.update
                )
        result.report["wall_seconds"]["load"] = load_seconds
        writer = write_outputs if len(streams) == 1 and base_map is None else write_team_outputs
        paths = writer(args.output, result)
        if hasattr(backend, "publish"):  # hadoop: the outputs also go to HDFS
            paths["hdfs"] = backend.publish(args.output)
    except ValueError as error:  # bad inputs, or a team that cannot be put into one map
        print(f"davinci map: {error}", file=sys.stderr)
        return 2
    except cluster_errors() as error:
        print(f"davinci map: {error}", file=sys.stderr)
        return 1
    for line in summary(result) if isinstance(result, MappingResult) else team_summary(result):
        print(line)
    for name, path in paths.items():
        print(f"{name}: {path}")
    if "seconds_per_scan" in result.report:
        start, end = (result.report["seconds_per_scan"][e] for e in ("start", "end"))
        print(
            f"per scan: start {1e3 * start['wall']:.1f} ms wall, {1e3 * start['cpu']:.1f} ms CPU; "
            f"end {1e3 * end['wall']:.1f} ms wall, {1e3 * end['cpu']:.1f} ms CPU"
        )
    return 0


def cluster_errors() -> tuple[type[Exception], ...]:
    """The Hadoop and HDFS errors the command reports. An except clause evaluates it only when
    an error reaches it, so a local run never imports the cluster and store modules (some 45 ms
    of start-up)."""
    from davinci.hadoop.errors import HadoopError
    from davinci.store.hdfs import HdfsUnavailableError

    return (HadoopError, HdfsUnavailableError)


def announce_application(application) -> None:
    tqdm.write(f"YARN {application.application_id}: {application.tracking_url}", file=sys.stderr)


def summary(result: MappingResult) -> list[str]:
    """What a run did, in a few lines: scans and time, filter, resampling, the map's size."""
    report, geometry = result.report, result.geometry
    seconds = report["wall_seconds"]
    island = report["selected"]["island"]
    neff = report["neff_history"][-1][island]
    lines = [
        f"scans: {report['scans']} in {seconds['mapping']:.1f} s of mapping "
        f"({seconds['load']:.1f} s loading) on the {report['backend']} backend",
        f"particles: {report['particles']} in {report['map_tasks_per_pass']} map task(s), "
        f"{report['passes']} pass(es); resamplings: {report['resample_count']}",
    ]
    if neff:
        lines.append(
            f"N_eff (selected island): last {neff[-1]:.1f}, mean {sum(neff) / len(neff):.1f}, "
            f"min {min(neff):.1f}"
        )
    if report["lineages"]:
        counts = ", ".join(f"{count} at scan {scan}" for scan, count in report["lineages"])
        lines.append(f"lineages (selected island): {counts}")
    lines.append(
        f"map: {geometry.width}x{geometry.height} cells at {geometry.resolution} m/cell "
        f"({geometry.width * geometry.resolution:.1f} m x "
        f"{geometry.height * geometry.resolution:.1f} m)"
    )
    return lines


def team_summary(result: TeamResult) -> list[str]:
    """A team build in a few lines: robots and scans, time, particles, the map's size."""
    report, occupancy = result.report, result.occupancy
    height, width = occupancy.data.shape
    scans = ", ".join(f"{robot} {count}" for robot, count in report["scans"].items())
    lines = [
        f"scans: {scans} in {report['wall_seconds']['mapping']:.1f} s of mapping on the "
        f"{report['backend']} backend",
        f"particles: {report['particles']} per batch in {report['map_tasks']} map task(s)",
        f"map: {width}x{height} cells at {occupancy.resolution} m/cell "
        f"({width * occupancy.resolution:.1f} m x {height * occupancy.resolution:.1f} m)",
    ]
    if report["continuation"]["ran"]:
        lines += [
            f"continued from the base map: {entry['robot']} scores "
            + (
                f"{entry['match_score_mean']:.2f} on it over {entry['overlap_scans']} scans"
                if entry["overlap_scans"]
                else "nothing on it (no scan overlaps it)"
            )
            for entry in report["continuation"]["batches"]
        ]
    return lines


def open_batches(
    inputs: list[str], robot: str | None, opener: Callable[..., ScanStream] | None = None
) -> list[ScanStream]:
    """One scan stream per robot: per input file, or per robot namespace of a bag that holds
    several (unless ``robot`` picks one). A CARMEN log names no robot: among several inputs, the
    k-th batch read from one is called ``robot<k>``."""
    opener = opener or open_scan_stream
    streams = []
    for path in inputs:
        streams += [opener(path, robot=name) for name in robots_to_read(path, robot)]
    if len(streams) > 1:
        for number, stream in enumerate(streams, start=1):
            if not str(stream.source).endswith(".bag"):
                stream.robot = f"robot{number}"
    return streams


def robots_to_read(path: str, robot: str | None) -> list[str | None]:
    """``[robot]`` if one is picked or ``path`` is no local bag, else the bag's robot namespaces
    (``[None]`` if it has none)."""
    if robot or not path.endswith(".bag") or "://" in path:
        return [robot]
    from davinci.io.bag import bag_robots  # rosbags' type store takes 70 ms: for bags only

    return bag_robots(path) or [None]
