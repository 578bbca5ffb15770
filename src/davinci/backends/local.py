"""The embedded backend: map tasks in a process pool on this machine's cores, reduce in-process."""

from __future__ import annotations

import multiprocessing
import os
import queue
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from davinci.backends import PassJob, TeamJob
from davinci.io import ScanStream
from davinci.maps import OccupancyMap
from davinci.slam.mapreduce import run_reduce
from davinci.slam.records import decode_record
from davinci.team.mapreduce import run_team_reduce, run_team_task

PROGRESS_POLL_SECONDS = 0.2

_worker_streams: list[ScanStream] = []
_worker_base: OccupancyMap | None = None
_worker_progress: multiprocessing.Queue | None = None
_worker_threads = 1


def _start_worker(
    streams: list[ScanStream],
    base: OccupancyMap | None,
    progress: multiprocessing.Queue,
    threads: int,
) -> None:
    # The streams (and the base map) are shipped once per worker process, not once per task.
    global _worker_streams, _worker_base, _worker_progress, _worker_threads
    _worker_streams, _worker_base = streams, base
    _worker_progress, _worker_threads = progress, threads


def _stream_of(record: bytes, streams: list[ScanStream]) -> ScanStream:
    """The stream a map task reads: its team batch's (a single run has one)."""
    return streams[decode_record(record, "map_task", [])[0].get("batch", 0)]


def _run_task_in_worker(record: bytes) -> bytes:
    stream = _stream_of(record, _worker_streams)
    return run_team_task(record, stream, _worker_base, _worker_progress.put, _worker_threads)


class LocalBackend:
    """Runs map tasks on up to ``workers`` cores (default: all of them).

    Fewer tasks than workers share the cores as threads within each task (one task: all of them,
    in this process); ``workers=1`` runs the tasks one after another in this process. The result
    does not depend on ``workers``: tasks are independent and seeded by their (pass, island)
    index, and threads only split a task's particles between them.
    """

    name = "local"

    def __init__(self, workers: int | None = None) -> None:
        self.workers = workers or os.cpu_count() or 1
        if self.workers < 1:
            raise ValueError(f"workers must be >= 1, got {self.workers}")

    def run_pass(self, job: PassJob, progress: Callable[[int], None] | None = None) -> bytes:
        return run_reduce(self._run_map_tasks(job.tasks, [job.scans], progress))

    def run_team(self, job: TeamJob, progress: Callable[[int], None] | None = None) -> bytes:
        islands = self._run_map_tasks(job.tasks, job.streams, progress, job.base_map)
        return run_team_reduce(islands, job.streams, job.team, job.base_map)

    def _run_map_tasks(
        self,
        tasks: list[bytes],
        streams: list[ScanStream],
        progress: Callable[[int], None] | None,
        base: OccupancyMap | None = None,
    ) -> list[bytes]:
        """The island records of ``tasks`` (continuations on ``base``), in task order."""
        report = progress or (lambda _count: None)
        workers = min(self.workers, len(tasks))
        threads = self.workers // workers
        if workers == 1:
            return [
                run_team_task(task, _stream_of(task, streams), base, report, threads)
                for task in tasks
            ]
        # fork: workers start in milliseconds with numba's compiled code already loaded, and it
        # works from any entry point (spawn re-runs an unguarded __main__, as console scripts are).
        context = multiprocessing.get_context("fork")
        updates = context.Queue()
        with ProcessPoolExecutor(
            workers,
            mp_context=context,
            initializer=_start_worker,
            initargs=(streams, base, updates, threads),
        ) as pool:
            pending = {pool.submit(_run_task_in_worker, task) for task in tasks}
            futures = list(pending)
            while pending:
                _, pending = wait(
                    pending, timeout=PROGRESS_POLL_SECONDS, return_when=FIRST_COMPLETED
                )
                _drain(updates, report)
            outputs = [future.result() for future in futures]
        _drain(updates, report)
        return outputs


def _drain(updates: multiprocessing.Queue, report: Callable[[int], None]) -> None:
    while True:
        try:
            report(updates.get_nowait())
        except queue.Empty:
            return
