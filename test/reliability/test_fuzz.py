"""schemathesis over every endpoint of a whole server.launch, map builds included: with limits
small enough that a fuzzed build is a cheap job, no request may give a 5xx.

``make test`` runs a short fuzz; ``DAVINCI_LONG=1`` (``make bench``) runs at least 5000 requests.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections import Counter
from pathlib import Path

from gateway.http_client import api

from reliability.launched import launch_server

LONG = os.environ.get("DAVINCI_LONG") == "1"
CHECKS = "not_a_server_error,status_code_conformance,content_type_conformance"
TINY_LIMITS = {
    "particles": 2,
    "resolution": 0.2,
    "max_particles": 3,
    "max_passes": 1,
    "max_tasks": 1,
    "max_bags_per_job": 2,
    "max_robots_per_job": 2,
    "max_region_cells": 250_000,
    "rate_per_s": 10_000,
    "rate_burst": 10_000,
}


def har_statuses(path: Path, url_part: str = "") -> Counter:
    """How many requests of the HAR file (whose URL holds ``url_part``) got each status."""
    entries = json.loads(path.read_text())["log"]["entries"]
    return Counter(
        entry["response"]["status"] for entry in entries if url_part in entry["request"]["url"]
    )


def test_fuzzing_every_endpoint_builds_included_gives_no_5xx(tmp_path, tokens, intel_bag_60):
    running = launch_server(tmp_path, tokens, robots="robot1,robot2", **TINY_LIMITS)
    try:
        seeded = api(running.gateway, "POST", "/bags?robot=robot1&build=1", body=intel_bag_60)
        assert seeded.status == 201, seeded.body
        command = [
            str(Path(sys.executable).with_name("schemathesis")),
            "run",
            f"{running.gateway.url}/api/v1/openapi.json",
            "--header",
            f"Authorization: Bearer {tokens.values['admin']}",
            "--checks",
            CHECKS,
            "--phases",
            "examples,coverage,fuzzing",
            "--max-examples",
            "400" if LONG else "12",
            "--seed",
            "1",
            "--workers",
            "1",  # hypothesis' ast.parse is not thread-safe on CPython 3.11
            "--request-timeout",
            "60",
            "--no-color",
            "--report",
            "har",
            "--report-har-path",
            str(tmp_path / "fuzz.har"),
        ]
        run = subprocess.run(command, capture_output=True, text=True, timeout=5400 if LONG else 900)
        statuses = har_statuses(tmp_path / "fuzz.har")
        builds = har_statuses(tmp_path / "fuzz.har", "/build")
        requests = sum(statuses.values())
        figures = {
            "requests": requests,
            "statuses": dict(sorted(statuses.items())),
            "build_statuses": dict(sorted(builds.items())),
        }
        print(f"fuzz: {figures}")
        write_figures(tmp_path, figures)
        assert not [status for status in statuses if status >= 500], figures
        assert run.returncode == 0, run.stdout[-6000:] + run.stderr[-2000:]
        assert requests >= (5000 if LONG else 300), figures
        assert builds[202] > 0, "fuzzed builds must get as far as a queued job"
    finally:
        running.launch.stop()


def write_figures(tmp_path: Path, figures: dict) -> None:
    """Figures for docs/reliability.md (davinci.bench.reliability reads DAVINCI_FIGURES)."""
    target = os.environ.get("DAVINCI_FIGURES")
    if target:
        with open(target, "a") as out:
            out.write(json.dumps({"fuzz": figures}) + "\n")
