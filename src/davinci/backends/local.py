"""The embedded backend: map tasks in a process pool on this machine's cores, reduce in-process."""

from __future__ import annotations

import multiprocessing
import os
import queue
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from davinci.backends import PassJob
from davinci.io import ScanStream
from davinci.slam.mapreduce import run_map_task, run_reduce

PROGRESS_POLL_SECONDS = 0.2

_worker_scans: ScanStream | None = None
_worker_progress: multiprocessing.Queue | None = None
_worker_threads = 1


def _start_worker(scans: ScanStream, progress: multiprocessing.Queue, threads: int) -> None:
    # The stream is shipped once per worker process, not once per task.
    global _worker_scans, _worker_progress, _worker_threads
    _worker_scans, _worker_progress, _worker_threads = scans, progress, threads


def _run_task_in_worker(record: bytes) -> bytes:
    return run_map_task(record, _worker_scans, _worker_progress.put, _worker_threads)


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
        report = progress or (lambda _count: None)
        workers = min(self.workers, len(job.tasks))
        threads = self.workers // workers
        if workers == 1:
            return run_reduce(
                [run_map_task(task, job.scans, report, threads) for task in job.tasks]
            )
        # fork: workers start in milliseconds with numba's compiled code already loaded, and it
        # works from any entry point (spawn re-runs an unguarded __main__, as console scripts are).
        context = multiprocessing.get_context("fork")
        updates = context.Queue()
        with ProcessPoolExecutor(
            workers,
            mp_context=context,
            initializer=_start_worker,
            initargs=(job.scans, updates, threads),
        ) as pool:
            pending = {pool.submit(_run_task_in_worker, task) for task in job.tasks}
            futures = list(pending)
            while pending:
                _, pending = wait(
                    pending, timeout=PROGRESS_POLL_SECONDS, return_when=FIRST_COMPLETED
                )
                _drain(updates, report)
            outputs = [future.result() for future in futures]
        _drain(updates, report)
        return run_reduce(outputs)


def _drain(updates: multiprocessing.Queue, report: Callable[[int], None]) -> None:
    while True:
        try:
            report(updates.get_nowait())
        except queue.Empty:
            return
