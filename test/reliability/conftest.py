"""Fixtures of the fault and load tests: the gateway tests' tokens, and a longer real bag."""

from __future__ import annotations

from pathlib import Path

import pytest
from gateway.conftest import tokens  # noqa: F401 - the same token file fixture
from testpaths import INTEL_LOG

from davinci.io import open_scan_stream
from davinci.io.bag import write_bag


@pytest.fixture(scope="session")
def long_bag(tmp_path_factory) -> Path:
    """300 Intel scans as robot1's bag: a map job of several seconds."""
    path = tmp_path_factory.mktemp("reliability") / "intel-300.bag"
    write_bag(path, open_scan_stream(INTEL_LOG)[:300], robot="robot1")
    return path


@pytest.fixture(scope="session")
def intel_bag_60(tmp_path_factory) -> bytes:
    """The first 60 Intel scans as robot1's bag, as bytes to upload."""
    path = tmp_path_factory.mktemp("reliability") / "intel-60.bag"
    write_bag(path, open_scan_stream(INTEL_LOG)[:60], robot="robot1")
    return path.read_bytes()
