"""The team map on Intel: three robots fused, and two batches (the second refining the first),
against one robot mapping the whole log, in the same run on the same machine.

Every build is a fresh ``davinci map`` process (wall time, CPU time of the process tree, peak
total PSS), 30 particles at 0.05 m. The robots are the Intel log cut into consecutive segments,
each with its odometry re-based to the origin at a heading of its own (davinci.team.split), so
nothing but the scans tells where they are relative to each other; the fused trajectory is
scored on all 92 Kümmerle relations, of which those whose ends two different robots saw measure
the cross-robot alignment.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import numpy as np

from davinci.bench.slam import DATASETS, INTEL_LOG, davinci_command, run_measured
from davinci.eval import load_relations, relation_errors
from davinci.eval.poses import DEFAULT_STAMP_TOLERANCE, match_stamps
from davinci.io import open_scan_stream
from davinci.io.bag import write_bag
from davinci.io.trajectory import read_team_trajectory, read_trajectory
from davinci.sim import simulate
from davinci.team.split import rebase_odometry, split_stream

PARTICLES, RESOLUTION, SEED = 30, 0.05, 0
SIM_ROUTES = (
    {"start_fraction": 0.0, "route_fraction": 0.7},
    {"start_fraction": 0.35, "route_fraction": 0.7},
    {"start_fraction": 0.7, "route_fraction": 0.7, "reverse": True},
)


def davinci_map(inputs: list[Path], out: Path, *extra: str) -> dict:
    """Run ``davinci map`` in a fresh process: wall, CPU seconds, peak total PSS, its report."""
    settings = ["--particles", str(PARTICLES), "--resolution", str(RESOLUTION), "--seed", str(SEED)]
    command = davinci_command("map", *map(str, inputs), "-o", str(out), *settings, *extra)
    return {**run_measured(command), "report": json.loads((out / "report.json").read_text())}


def relation_scores(trajectories: dict[str, np.ndarray]) -> tuple:
    """(all relations, the cross-robot ones) of a team's merged trajectory."""
    relations = load_relations(DATASETS / "intel.relations")
    poses = np.concatenate(list(trajectories.values()))
    owner = np.concatenate([np.full(len(t), n) for n, t in enumerate(trajectories.values())])
    order = np.argsort(poses[:, 0], kind="stable")
    poses, owner = poses[order], owner[order]
    ends = [match_stamps(relations[:, k], poses[:, 0], DEFAULT_STAMP_TOLERANCE) for k in (0, 1)]
    crossing = (ends[0] >= 0) & (ends[1] >= 0) & (owner[ends[0]] != owner[ends[1]])
    cross = relation_errors(poses, relations[crossing]) if crossing.any() else None
    return relation_errors(poses, relations), cross


def _row(name: str, run: dict, single: dict, scores: tuple) -> str:
    everything, cross = scores
    team = run["report"].get("team", {}).get("seconds", {})
    placement = f"{team['placement']:.1f}" if team else "-"
    cross_text = (
        f"{cross.trans_mean:.3f} / {cross.rot_mean_deg:.2f} ({cross.count})" if cross else "-"
    )
    return (
        f"| {name} | {run['wall']:.1f} | {run['wall'] / single['wall']:.2f} | {run['cpu']:.1f} | "
        f"{run['cpu'] / single['cpu']:.2f} | {run['total_memory']:.0f} | {placement} | "
        f"{everything.trans_mean:.3f} / {everything.rot_mean_deg:.2f} ({everything.count}) | "
        f"{cross_text} |"
    )


def continuation_summary(refinement: dict) -> str:
    """What SLAM continuing from the base map cost and how its path fits the base map."""
    report = refinement["report"]
    continuation = report["continuation"]
    (entry,) = continuation["batches"]
    return (
        f"The refinement (v2) continues the batch's FastSLAM from v1's map: that second job took "
        f"{continuation['seconds']['job']:.1f} s of the v2 build's "
        f"{report['wall_seconds']['mapping']:.1f} s of mapping; its path scores "
        f"{entry['match_score_mean']:.3f} (mean) against v1's map over the "
        f"{entry['overlap_scans']} of {entry['scans']} scans that overlap it, and it moved the "
        f"placed path by {entry['shift_from_placed_m']['mean']:.3f} m on average "
        f"({entry['shift_from_placed_m']['max']:.3f} m, {entry['turn_from_placed_deg']:.2f} deg "
        "at most)."
    )


def simulated_team(folder: Path) -> str:
    """Three robots on different routes in each world: ATE per robot with ONE team transform."""
    from davinci.eval.ate import align_rigid_2d

    lines = []
    for world in ("office", "warehouse", "corridor-loop"):
        rng = np.random.default_rng(1)
        bags, truths = [], []
        for number, route in enumerate(SIM_ROUTES, start=1):
            run = simulate(world, seed=10 + number, robot=f"robot{number}", **route)
            stream = rebase_odometry(run.stream, np.array([0, 0, rng.uniform(-np.pi, np.pi)]))
            bags.append(folder / f"{world}-robot{number}.bag")
            write_bag(bags[-1], stream)
            truths.append(run.truth)
        figures = davinci_map(bags, folder / f"{world}-team")
        paths = read_team_trajectory(folder / f"{world}-team" / "trajectory.txt")
        estimated = np.concatenate([paths[f"robot{n}"][:, 1:3] for n in (1, 2, 3)])
        x, y, theta = align_rigid_2d(estimated, np.concatenate([t[:, 1:3] for t in truths]))
        rotation = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
        ates = [
            np.sqrt(
                np.mean(
                    np.sum(
                        (paths[f"robot{n}"][:, 1:3] @ rotation.T + [x, y] - truth[:, 1:3]) ** 2,
                        axis=1,
                    )
                )
            )
            for n, truth in zip((1, 2, 3), truths, strict=True)
        ]
        lines.append(
            f"| {world} | {figures['wall']:.1f} | "
            + " | ".join(f"{ate:.3f}" for ate in ates)
            + " |"
        )
    return "\n".join(
        [
            "| world | wall s | robot1 ATE m | robot2 ATE m | robot3 ATE m |",
            "|---|---|---|---|---|",
            *lines,
        ]
    )


def run() -> str:
    intel = open_scan_stream(INTEL_LOG)
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        single = davinci_map([INTEL_LOG], folder / "single")
        whole = {"robot1": read_trajectory(folder / "single" / "trajectory.txt")}
        rows.append(_row("one robot, whole log", single, single, relation_scores(whole)))
        print(rows[-1], flush=True)

        trio = []
        for robot in split_stream(intel, 3, seed=1):
            trio.append(folder / f"{robot.robot}.bag")
            write_bag(trio[-1], robot)
        fused = davinci_map(trio, folder / "trio")
        paths = read_team_trajectory(folder / "trio" / "trajectory.txt")
        rows.append(_row("3 robots fused", fused, single, relation_scores(paths)))
        print(rows[-1], flush=True)

        first, second = split_stream(intel, 2, seed=3)
        halves = []
        for robot in (first, second):
            halves.append(folder / f"half-{robot.robot}.bag")
            write_bag(halves[-1], robot)
        version1 = davinci_map(halves[:1], folder / "v1")
        version2 = davinci_map(
            halves[1:], folder / "v2", "--base-map", str(folder / "v1" / "map.yaml")
        )
        both = {
            "robot1": read_trajectory(folder / "v1" / "trajectory.txt"),
            **read_team_trajectory(folder / "v2" / "trajectory.txt"),
        }
        combined = {
            "wall": version1["wall"] + version2["wall"],
            "cpu": version1["cpu"] + version2["cpu"],
            "total_memory": max(version1["total_memory"], version2["total_memory"]),
            "report": version2["report"],
        }
        rows.append(
            _row("2 batches (v1, then v2 refines it)", combined, single, relation_scores(both))
        )
        print(rows[-1], flush=True)
        continued = continuation_summary(version2)
        print(continued, flush=True)
        simulated = simulated_team(folder)
    table = "\n".join(
        [
            "| build | wall s | wall / one robot | CPU s | CPU / one robot | peak total MiB "
            "| placement s | relations m / deg (count) | cross-robot m / deg (count) |",
            "|---|---|---|---|---|---|---|---|---|",
            *rows,
        ]
    )
    return (
        "## Team map on Intel (3 robots, 2 batches) and in the simulator\n\n"
        f"`davinci map A.bag B.bag C.bag -o OUT --particles {PARTICLES} --resolution "
        f"{RESOLUTION} --seed {SEED}` (local backend): the Intel log as three robots with "
        "unrelated odometry frames, and as two batches where the second refines the first "
        "(`--base-map`), against one robot mapping the whole log in the same run. Targets "
        "(issue 12): relations at most 0.035 m / 0.6 deg over all 92; placement is the team "
        "reduce's global registration. The localization latency is in its own section.\n\n"
        f"{table}\n\n{continued}\n\nThree simulated robots on different routes (70 % of the "
        "loop each from its own start, the third the other way round), odometry re-based to "
        "unknown starts; ATE per robot after ONE rigid transform for the whole team "
        "(target 0.10 m):\n\n"
        f"{simulated}"
    )
