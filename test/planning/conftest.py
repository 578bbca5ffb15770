"""The Intel map at 0.05 m the planning tests plan on, made once per test session."""

from __future__ import annotations

import pytest
from testpaths import INTEL_LOG, INTEL_REFERENCE

from davinci.bench.reference_map import cached_map_at_poses
from davinci.maps import OccupancyMap, read_map_server


@pytest.fixture(scope="session")
def intel_map_yaml(tmp_path_factory: pytest.TempPathFactory):
    return cached_map_at_poses(tmp_path_factory.mktemp("intel-map"), INTEL_LOG, INTEL_REFERENCE)


@pytest.fixture(scope="session")
def intel_map(intel_map_yaml) -> OccupancyMap:
    return read_map_server(intel_map_yaml)
