"""The job queue of map-building jobs: bounded concurrency, progress, persisted across restarts.

A job is a plain record (:class:`Job`); a runner function does the work and reports progress. The
queue knows nothing of ROS or of FastSLAM: the server node passes the runner and listens.
"""

from __future__ import annotations

import json
import os
import queue
import threading
import time
import traceback
import uuid
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

QUEUED, RUNNING, SUCCEEDED, FAILED = "queued", "running", "succeeded", "failed"


@dataclass
class Job:
    """One map-building job as robots and people see it."""

    job_id: str
    map_name: str
    request: dict[str, Any]
    state: str = QUEUED
    progress: float = 0.0
    message: str = ""
    map_version: int = 0
    created: float = field(default_factory=time.time)
    updated: float = field(default_factory=time.time)

    @property
    def finished(self) -> bool:
        return self.state in (SUCCEEDED, FAILED)


Runner = Callable[[Job, Callable[[float, str], None]], int]
"""Does a job's work, calling ``progress(fraction, message)``; returns the map version it wrote."""


class JobQueue:
    """Runs jobs on at most ``max_concurrent`` worker threads, in submission order.

    Every state change is written to ``state_file`` (atomically) and passed to ``on_change``.
    A queue opened on the state file of a stopped server re-queues the jobs that had not finished.
    """

    def __init__(
        self,
        runner: Runner,
        state_file: Path,
        *,
        max_concurrent: int = 1,
        on_change: Callable[[Job], None] = lambda job: None,
    ) -> None:
        self._runner = runner
        self._state_file = Path(state_file)
        self._on_change = on_change
        self._lock = threading.Lock()
        self._jobs: dict[str, Job] = {}
        self._pending: queue.Queue[Job | None] = queue.Queue()
        self._stopping = threading.Event()
        # Daemon workers: a server that is asked to stop exits at once, and the job it was running
        # is re-queued when it starts again (its state file still says running).
        self._workers = [
            threading.Thread(target=self._work, name=f"job-worker-{n}", daemon=True)
            for n in range(max_concurrent)
        ]
        for job in self._load():
            self._jobs[job.job_id] = job
        for job in sorted(self._jobs.values(), key=lambda job: job.created):
            if not job.finished:
                self._update(job, state=QUEUED, progress=0.0, message="re-queued after restart")
                self._pending.put(job)
        for worker in self._workers:
            worker.start()

    def submit(self, map_name: str, request: dict[str, Any]) -> Job:
        job = Job(job_id=uuid.uuid4().hex[:12], map_name=map_name, request=request)
        with self._lock:
            self._jobs[job.job_id] = job
        self._update(job, message="waiting for a worker")
        self._pending.put(job)
        return job

    def get(self, job_id: str) -> Job | None:
        with self._lock:
            return self._jobs.get(job_id)

    def jobs(self) -> list[Job]:
        with self._lock:
            return sorted(self._jobs.values(), key=lambda job: job.created)

    def shutdown(self) -> None:
        """Start no more jobs (queued ones stay queued in the state file for the next start)."""
        self._stopping.set()
        for _ in self._workers:
            self._pending.put(None)

    def _work(self) -> None:
        while (job := self._pending.get()) is not None and not self._stopping.is_set():
            self._run(job)

    def _run(self, job: Job) -> None:
        self._update(job, state=RUNNING, progress=0.0, message="started")

        def progress(fraction: float, message: str) -> None:
            self._update(job, progress=min(max(fraction, 0.0), 1.0), message=message)

        try:
            version = self._runner(job, progress)
        except Exception as error:  # a failed job is reported, never a crashed server
            detail = str(error) or type(error).__name__
            self._update(job, state=FAILED, message=detail)
            self._log_failure(job, traceback.format_exc())
        else:
            self._update(
                job,
                state=SUCCEEDED,
                progress=1.0,
                map_version=version,
                message=f"map {job.map_name} version {version} is served",
            )

    def _update(self, job: Job, **changes: Any) -> None:
        with self._lock:
            for name, value in changes.items():
                setattr(job, name, value)
            job.updated = time.time()
            self._save()
        self._on_change(job)

    def _save(self) -> None:
        records = [asdict(job) for job in self._jobs.values()]
        partial = self._state_file.with_name(self._state_file.name + ".partial")
        partial.write_text(json.dumps(records, indent=1))
        os.replace(partial, self._state_file)

    def _load(self) -> list[Job]:
        if not self._state_file.exists():
            return []
        return [Job(**record) for record in json.loads(self._state_file.read_text())]

    def _log_failure(self, job: Job, trace: str) -> None:
        log = self._state_file.with_name(f"job-{job.job_id}.log")
        log.write_text(trace)
