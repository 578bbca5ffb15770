"""Where map tasks run: the Backend interface and the registry of backends by name.

A backend executes one pass of a FastSLAM run: all its map tasks (:func:`run_map_task`), then the
reduce (:func:`run_reduce`), and returns the reduction record; or a team build: every robot
batch's map tasks, then the team reduce (:func:`davinci.team.mapreduce.run_team_reduce`). The
embedded default is ``local`` (a process pool on this machine); the Hadoop backend runs the same
functions as a MapReduce job.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

from davinci.io import ScanStream
from davinci.maps import OccupancyMap
from davinci.team.config import TeamConfig


@dataclass(frozen=True)
class PassJob:
    """One pass of a run: its map task records and the scan stream they read."""

    tasks: list[bytes]
    scans: ScanStream
    """The whole stream (each task picks its own window); ``scans.source`` names the file."""


@dataclass(frozen=True)
class TeamJob:
    """A team build: every batch's map tasks (meta ``batch`` indexes ``streams``), the team
    reduce's settings, and the map it refines (None: a new map). Refining, a second such job
    carries the continuation's tasks, which map each batch on top of ``base_map``."""

    tasks: list[bytes]
    streams: list[ScanStream]
    team: TeamConfig
    base_map: OccupancyMap | None = None


class Backend(Protocol):
    name: str

    def run_pass(self, job: PassJob, progress: Callable[[int], None] | None = None) -> bytes:
        """Run every map task of ``job`` and the reduce; return the reduction record.

        ``progress`` is called (in the caller's process) with the number of scans just processed.
        """
        ...

    def run_team(self, job: TeamJob, progress: Callable[[int], None] | None = None) -> bytes:
        """Run every batch's map tasks and the team reduce; return the team_reduction record."""
        ...


BACKENDS = {
    "local": "davinci.backends.local:LocalBackend",
    "hadoop": "davinci.backends.hadoop:HadoopBackend",
}
"""Backend name -> "module:class"; other backends (hadoop) add themselves here."""


def get_backend(name: str, **options: object) -> Backend:
    """The backend called ``name``, constructed with ``options``."""
    if name not in BACKENDS:
        raise ValueError(f"unknown backend {name!r}; known: {', '.join(sorted(BACKENDS))}")
    module, cls = BACKENDS[name].split(":")
    return getattr(importlib.import_module(module), cls)(**options)
