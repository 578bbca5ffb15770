"""Trajectory files: a line ``timestamp x y theta`` per pose, as in intel-reference.txt.

A team's trajectory adds the robot's name as a fifth field (``timestamp x y theta robot``), every
robot's poses in one common map frame, in time order.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from davinci.io.errors import DataError
from davinci.io.table import read_number_table
from davinci.names import validate_name

TRAJECTORY_FIELDS = ("timestamp", "x", "y", "theta")
TEAM_TRAJECTORY_FIELDS = (*TRAJECTORY_FIELDS, "robot")


def _is_team_file(path: str | Path) -> bool:
    """Whether the first pose line has the team layout's fifth field."""
    with open(path) as lines:
        for line in lines:
            words = line.split("#", 1)[0].split()
            if words:
                return len(words) == len(TEAM_TRAJECTORY_FIELDS)
    return False


def read_trajectory(path: str | Path) -> np.ndarray:
    """Read a trajectory file into an (N, 4) float64 array of ``timestamp, x, y, theta`` rows.

    A team's file gives every robot's poses together, in time order.
    """
    if _is_team_file(path):
        poses = np.concatenate(list(read_team_trajectory(path).values()))
        return poses[np.argsort(poses[:, 0], kind="stable")]
    return read_number_table(path, TRAJECTORY_FIELDS, "poses")


def read_team_trajectory(path: str | Path) -> dict[str, np.ndarray]:
    """Read a team trajectory file: robot name -> (N, 4) ``timestamp, x, y, theta`` rows."""
    rows: dict[str, list[list[float]]] = {}
    with open(path) as lines:
        for number, line in enumerate(lines, start=1):
            words = line.split("#", 1)[0].split()
            if not words:
                continue
            if len(words) != len(TEAM_TRAJECTORY_FIELDS):
                raise DataError(
                    path,
                    f"expected {len(TEAM_TRAJECTORY_FIELDS)} fields "
                    f"'{' '.join(TEAM_TRAJECTORY_FIELDS)}', got {len(words)}",
                    line=number,
                )
            try:
                validate_name("robot", words[4])
                pose = [float(value) for value in words[:4]]
            except ValueError as error:
                raise DataError(path, str(error), line=number) from None
            rows.setdefault(words[4], []).append(pose)
    if not rows:
        raise DataError(path, "no poses in file")
    return {robot: np.asarray(poses, dtype=np.float64) for robot, poses in rows.items()}


def write_trajectory(path: str | Path, poses: np.ndarray, comment: str | None = None) -> None:
    """Write an (N, 4) array of ``timestamp, x, y, theta`` rows (microsecond stamps, as CARMEN)."""
    poses = np.asarray(poses, dtype=np.float64)
    if poses.ndim != 2 or poses.shape[1] != 4:
        raise ValueError(f"trajectory must be (N, 4) timestamp x y theta, got shape {poses.shape}")
    with open(path, "w") as out:
        if comment:
            out.write(f"# {comment}\n")
        out.write("# timestamp x y theta\n")
        for stamp, x, y, theta in poses:
            out.write(f"{stamp:.6f} {x:.6f} {y:.6f} {theta:.6f}\n")


def write_team_trajectory(
    path: str | Path, trajectories: dict[str, np.ndarray], comment: str | None = None
) -> None:
    """Write every robot's (N, 4) ``timestamp, x, y, theta`` rows as ``... robot`` lines, in
    time order (a robot's own order where stamps tie)."""
    rows = []
    for robot, poses in trajectories.items():
        validate_name("robot", robot)
        poses = np.asarray(poses, dtype=np.float64)
        if poses.ndim != 2 or poses.shape[1] != 4:
            raise ValueError(f"{robot}'s trajectory must be (N, 4), got shape {poses.shape}")
        rows += [(float(pose[0]), robot, index, pose) for index, pose in enumerate(poses)]
    rows.sort(key=lambda row: row[:3])
    with open(path, "w") as out:
        if comment:
            out.write(f"# {comment}\n")
        out.write("# timestamp x y theta robot\n")
        for stamp, robot, _, (_, x, y, theta) in rows:
            out.write(f"{stamp:.6f} {x:.6f} {y:.6f} {theta:.6f} {robot}\n")
