"""Fixtures of the team-map tests: the Intel log split into robots, and their team builds."""

from __future__ import annotations

import pytest
from testpaths import INTEL_LOG

from davinci.backends import get_backend
from davinci.io import ScanStream, open_scan_stream
from davinci.pipeline.team import TeamResult, run_team_mapping
from davinci.slam.config import SlamConfig
from davinci.team.split import split_stream

TEAM_CONFIG = SlamConfig(particles=30, resolution=0.05, seed=0)
"""The accuracy runs: the single-robot Intel targets' settings."""
QUICK_CONFIG = SlamConfig(particles=10, resolution=0.05, seed=0)


@pytest.fixture(scope="session")
def intel_stream() -> ScanStream:
    return open_scan_stream(INTEL_LOG)


@pytest.fixture(scope="session")
def intel_pair(intel_stream: ScanStream) -> list[ScanStream]:
    """The first 240 Intel scans as two robots of 120 (they share the first corridor)."""
    return split_stream(intel_stream[:240], 2, seed=1)


@pytest.fixture(scope="session")
def intel_trio(intel_stream: ScanStream) -> list[ScanStream]:
    """The whole Intel log as three robots of about 303 scans each."""
    return split_stream(intel_stream, 3, seed=1)


@pytest.fixture(scope="session")
def intel_trio_map(intel_trio: list[ScanStream]) -> TeamResult:
    return run_team_mapping(intel_trio, TEAM_CONFIG, get_backend("local"))
