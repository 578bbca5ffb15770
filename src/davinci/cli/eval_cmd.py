"""``davinci eval TRAJECTORY``: how accurate a trajectory is, by the relation metric and by ATE,
and, with no ground truth at all, how well it agrees with its own scans where the robot came
back."""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path

import numpy as np

from davinci.eval import AteScore, RelationScore, ate_rmse, load_relations, relation_errors
from davinci.eval.poses import DEFAULT_STAMP_TOLERANCE
from davinci.eval.revisits import REACH, RevisitScore, revisit_score
from davinci.io import DataError, open_scan_stream
from davinci.io.trajectory import read_trajectory

SCAN_LOG_SUFFIXES = (".clf", ".log", ".gz", ".bag")


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "eval",
        help="score a trajectory against ground-truth relations and/or a reference",
        description=(
            "Score a trajectory by the relation metric of Kümmerle et al. 2009 (mean +- std of "
            "translational error in m and absolute rotational error in deg over relative pose "
            "relations) and by the absolute trajectory error (position RMSE after the best rigid "
            "2-D alignment to a reference). Stamps match the trajectory pose of nearest stamp "
            "within --tolerance seconds; a relation with either stamp unmatched is skipped and "
            "counted as skipped, never scored as an error; likewise for ATE poses."
        ),
    )
    parser.add_argument(
        "trajectory",
        help="trajectory file (timestamp x y theta per line), or a CARMEN log / bag to score its "
        "raw odometry",
    )
    parser.add_argument("--relations", help="relations file (t1 t2 x y z roll pitch yaw per line)")
    parser.add_argument("--reference", help="reference trajectory file for ATE")
    parser.add_argument(
        "--scans",
        metavar="LOG",
        help="the CARMEN log or bag the trajectory was mapped from: score how closely each "
        "return lies to the nearest return of another part of the run (no ground truth needed)",
    )
    parser.add_argument(
        "--tolerance",
        type=float,
        default=DEFAULT_STAMP_TOLERANCE,
        help="seconds within which stamps match (default %(default)s)",
    )
    parser.add_argument("--json", action="store_true", help="print the scores as JSON")
    parser.set_defaults(func=run, parser=parser)


def load_poses(path: str) -> np.ndarray:
    """(N, 4) ``timestamp x y theta``: a trajectory file, or the odometry of a scan log or bag."""
    if path.endswith(SCAN_LOG_SUFFIXES):
        stream = open_scan_stream(path)
        return np.column_stack((stream.stamps(), stream.odom_poses()))
    return read_file(read_trajectory, path)


def scans_revisits(log: str, poses: np.ndarray, tolerance: float) -> RevisitScore:
    """The revisit consistency of ``poses`` over the scans of ``log``."""
    stream = open_scan_stream(log)
    return revisit_score(
        stream.scans, poses, stream.laser_offset, stream.max_range, tolerance=tolerance
    )


def read_file(reader: Callable[[str], np.ndarray], path: str) -> np.ndarray:
    """``reader(path)``, with a missing or unreadable file reported as the DataError it is."""
    try:
        return reader(path)
    except OSError as error:
        raise DataError(path, f"cannot read file ({error.strerror or error})") from None


def format_table(
    trajectory: str,
    poses: int,
    relations: RelationScore | None,
    ate: AteScore | None,
    tolerance: float,
    revisits: RevisitScore | None = None,
) -> str:
    """The scores as the lines `davinci eval` prints."""
    lines = [f"trajectory  {trajectory}  ({poses} poses, stamps matched within {tolerance} s)"]
    if relations is not None:
        lines += [
            f"relations   {relations.count} scored, {relations.skipped} skipped (stamp unmatched)",
            f"  translational error  {relations.trans_mean:.3f} +- {relations.trans_std:.3f} m",
            f"  rotational error     {relations.rot_mean_deg:.2f} +- {relations.rot_std_deg:.2f} "
            "deg",
        ]
    if ate is not None:
        x, y, theta = ate.alignment
        lines += [
            f"ATE         {ate.count} poses scored, {ate.skipped} skipped (no reference pose)",
            f"  RMSE                 {ate.rmse:.3f} m",
            f"  alignment            x {x:.3f} m, y {y:.3f} m, theta {math.degrees(theta):.2f} deg",
        ]
    if revisits is not None:
        lines += [
            f"revisits    {revisits.count} sampled returns with another visit's within {REACH} m",
            f"  median distance      {1e3 * revisits.median:.1f} mm",
            f"  90th percentile      {1e3 * revisits.p90:.1f} mm",
        ]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    if args.relations is None and args.reference is None and args.scans is None:
        args.parser.error("give --relations, --reference, --scans or several")
    if not (args.tolerance >= 0):
        args.parser.error(f"--tolerance must be >= 0 seconds, got {args.tolerance}")
    poses = load_poses(args.trajectory)
    true_relations = read_file(load_relations, args.relations) if args.relations else None
    reference = read_file(read_trajectory, args.reference) if args.reference else None
    try:
        relations = (
            None
            if true_relations is None
            else relation_errors(poses, true_relations, tolerance=args.tolerance)
        )
        ate = None if reference is None else ate_rmse(poses, reference, tolerance=args.tolerance)
        revisits = None if args.scans is None else scans_revisits(args.scans, poses, args.tolerance)
    except ValueError as error:  # nothing to score: the files are well formed but do not match
        print(f"davinci eval: {error}", file=sys.stderr)
        return 2
    if args.json:
        report = {
            "trajectory": str(Path(args.trajectory)),
            "poses": len(poses),
            "tolerance_s": args.tolerance,
            "relations": relations.as_dict() if relations else None,
            "ate": ate.as_dict() if ate else None,
            "revisits": asdict(revisits) if revisits else None,
        }
        print(json.dumps(report, indent=2))
    else:
        print(format_table(args.trajectory, len(poses), relations, ate, args.tolerance, revisits))
    return 0
