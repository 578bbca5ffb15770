"""The fault and load run: clients mixing uploads, map reads and builds against server.launch
while its parts are killed with SIGKILL at random moments; what it measured, and what is left.

Clients behave like robots: an upload is sent again until it is acknowledged (a retry of a
stored bag is a 200 with the same record), and some uploads are abandoned half-way (the robot
lost its link) and never sent whole. Builds are retried until queued; map reads are timed.
"""

from __future__ import annotations

import contextlib
import http.client
import os
import random
import signal
import socket
import threading
import time
import urllib.error
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from gateway.http_client import Answer, api

from davinci.ros.launch import descendants
from reliability.launched import Launched

RETRY_STATUSES = (429, 503, 504)


@dataclass
class Outcome:
    acknowledged: dict[str, str] = field(default_factory=dict)
    """sha256 -> bag_id of every upload the gateway acknowledged (200/201)."""
    created: int = 0
    abandoned: set[str] = field(default_factory=set)
    """sha256 of uploads cut off half-way and never sent whole."""
    retries: int = 0
    read_latencies_s: list[float] = field(default_factory=list)
    read_failures: int = 0
    jobs: list[str] = field(default_factory=list)
    kills: list[tuple[float, str]] = field(default_factory=list)
    unexpected: list[str] = field(default_factory=list)
    """Answers no client should get (5xx other than 503/504, 4xx to valid requests)."""
    lock: threading.Lock = field(default_factory=threading.Lock)

    def figures(self) -> dict:
        latencies = np.array(self.read_latencies_s) * 1000.0
        percentile = (lambda q: float(np.percentile(latencies, q))) if len(latencies) else None
        return {
            "uploads_acknowledged": len(self.acknowledged),
            "uploads_created": self.created,
            "uploads_abandoned": len(self.abandoned),
            "upload_retries": self.retries,
            "map_reads": len(self.read_latencies_s),
            "map_read_failures": self.read_failures,
            "map_read_p50_ms": percentile(50) if percentile else None,
            "map_read_p99_ms": percentile(99) if percentile else None,
            "jobs": len(self.jobs),
            "kills": [what for _, what in self.kills],
        }


def call(running: Launched, method: str, path: str, **kwargs) -> Answer | None:
    """A request; None when the gateway could not be reached (killed, restarting)."""
    try:
        return api(running.gateway, method, path, timeout=120, **kwargs)
    except (urllib.error.URLError, http.client.HTTPException, OSError):
        return None


def upload(
    running: Launched, outcome: Outcome, robot: str, body: bytes, sha: str, deadline: float
) -> None:
    while time.monotonic() < deadline:
        answer = call(running, "POST", f"/bags?robot={robot}", body=body)
        if answer is not None and answer.status in (200, 201):
            with outcome.lock:
                outcome.acknowledged[sha] = answer.json()["bag"]["bag_id"]
                outcome.created += answer.status == 201
            return
        if answer is not None and answer.status not in RETRY_STATUSES:
            outcome.unexpected.append(f"upload: {answer.status} {answer.body[:200]!r}")
            return
        with outcome.lock:
            outcome.retries += 1
        time.sleep(0.5)
    outcome.unexpected.append("upload: never acknowledged")


def abandon(running: Launched, robot: str, body: bytes) -> None:
    """Send half of an upload, then drop the connection, as a robot losing its link."""
    host, port = running.gateway.url.removeprefix("http://").split(":")
    header = running.gateway.tokens.header("admin")["Authorization"]
    with (
        contextlib.suppress(OSError),
        socket.create_connection((host, int(port)), timeout=10) as raw,
    ):
        raw.sendall(
            f"POST /api/v1/bags?robot={robot} HTTP/1.1\r\nHost: x\r\nAuthorization: {header}\r\n"
            f"Content-Length: {len(body)}\r\n\r\n".encode()
            + body[: len(body) // 2]
        )


def uploader(
    running: Launched,
    outcome: Outcome,
    bags: list[tuple[str, bytes, str]],
    seed: int,
    pace_s: float,
    deadline: float,
) -> None:
    rng = random.Random(seed)
    for robot, body, sha in bags:
        time.sleep(rng.uniform(0, 2 * pace_s))
        if rng.random() < 0.25:
            outcome.abandoned.add(sha)
            abandon(running, robot, body)
        else:
            upload(running, outcome, robot, body, sha, deadline)


def reader(running: Launched, outcome: Outcome, stop: threading.Event) -> None:
    while not stop.is_set():
        started = time.monotonic()
        answer = call(running, "GET", "/maps/building.png?x=-5&y=-5&w=10&h=10")
        if answer is not None and answer.status == 200:
            outcome.read_latencies_s.append(time.monotonic() - started)
        else:
            outcome.read_failures += 1
            if answer is not None and answer.status not in RETRY_STATUSES:
                outcome.unexpected.append(f"map read: {answer.status} {answer.body[:200]!r}")
            time.sleep(0.2)
        time.sleep(0.05)


def builder(
    running: Launched,
    outcome: Outcome,
    stop: threading.Event,
    period_s: float,
    deadline: float,
) -> None:
    """A build every ``period_s``, each sent again (every 2 s) until it is queued, the last one
    also after ``stop`` (until ``deadline``): a build asked for during the faults must be queued
    once the services are back, however long their restarts take (on a slow machine the gateway
    and the server were still coming back when the faults' minute ended)."""
    queued = True
    while time.monotonic() < deadline:
        if not queued:
            time.sleep(2.0)
        elif stop.wait(period_s):
            return
        answer = call(running, "POST", "/maps/building/build", json_body={"robots": ["robot1"]})
        queued = answer is not None and answer.status == 202
        if queued:
            outcome.jobs.append(answer.json()["job_id"])
        elif answer is not None and answer.status not in RETRY_STATUSES:
            outcome.unexpected.append(f"build: {answer.status} {answer.body[:200]!r}")


def kill_recorder(running: Launched) -> None:
    """SIGKILL one ``record`` process of the collector (rosbag's recorder itself)."""
    collector = running.wait_for_node("/data_collector")
    for pid in descendants(collector):
        with contextlib.suppress(OSError):
            if Path(os.readlink(f"/proc/{pid}/exe")).name == "record":
                os.kill(pid, signal.SIGKILL)
                return
    raise AssertionError("no recorder to kill")


def killer(
    running: Launched,
    outcome: Outcome,
    faults: dict[str, Callable[[], None]],
    times: list[float],
    started: float,
) -> None:
    for moment, name in sorted(zip(times, faults, strict=True)):
        time.sleep(max(0.0, started + moment - time.monotonic()))
        faults[name]()
        outcome.kills.append((time.monotonic() - started, name))


def run_faults(
    running: Launched,
    bags: list[tuple[str, bytes, str]],
    faults: dict[str, Callable[[], None]],
    *,
    clients: int,
    duration_s: float,
    seed: int,
) -> Outcome:
    """``clients`` uploaders (sharing ``bags``), readers and one builder for ``duration_s``, the
    ``faults`` each struck once at a random moment; returns once every upload is acknowledged."""
    rng = random.Random(seed)
    outcome = Outcome()
    stop = threading.Event()
    started = time.monotonic()
    deadline = started + duration_s + 600
    shares = [bags[k::clients] for k in range(clients)]
    times = [rng.uniform(0.1, 0.8) * duration_s for _ in faults]
    threads = [
        threading.Thread(
            target=uploader,
            args=(running, outcome, share, seed + k, duration_s / max(len(share), 1), deadline),
        )
        for k, share in enumerate(shares)
    ]
    threads += [
        threading.Thread(target=reader, args=(running, outcome, stop)) for _ in range(clients)
    ]
    threads.append(
        threading.Thread(target=builder, args=(running, outcome, stop, duration_s / 4, deadline))
    )
    threads.append(threading.Thread(target=killer, args=(running, outcome, faults, times, started)))
    for thread in threads:
        thread.start()
    time.sleep(duration_s)
    stop.set()
    for thread in threads:
        thread.join()
    return outcome
