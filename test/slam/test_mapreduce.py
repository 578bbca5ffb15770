"""The MapReduce decomposition on real Intel scans: determinism, passes, faithful mode, records."""

import numpy as np
import pytest
from testpaths import INTEL_LOG

from davinci.backends import get_backend
from davinci.io import open_scan_stream
from davinci.pipeline.single import run_mapping
from davinci.slam.config import SlamConfig
from davinci.slam.mapreduce import next_pass_tasks, plan_first_pass, run_map_task, run_reduce
from davinci.slam.records import RecordError, decode_record, encode_record

SMALL = dict(particles=4, tasks=2, resolution=0.1, seed=5)


@pytest.fixture(scope="module")
def intel_prefix():
    return open_scan_stream(INTEL_LOG)[:60]


def test_same_seed_gives_the_same_trajectory_whatever_the_pool_size(intel_prefix):
    config = SlamConfig(**SMALL, passes=2)
    serial = run_mapping(intel_prefix, config, get_backend("local", workers=1))
    pooled = run_mapping(intel_prefix, config, get_backend("local", workers=2))
    np.testing.assert_array_equal(serial.trajectory, pooled.trajectory)
    np.testing.assert_array_equal(serial.log_odds, pooled.log_odds)
    assert serial.report["passes"] == 2
    other_seed = run_mapping(intel_prefix, config.with_changes(seed=6), get_backend("local"))
    assert not np.array_equal(other_seed.trajectory, serial.trajectory)


def test_threads_sharing_one_island_give_the_same_trajectory(intel_prefix):
    config = SlamConfig(**dict(SMALL, tasks=1, particles=5))
    (task,) = plan_first_pass(config, len(intel_prefix))
    alone = decode_record(run_map_task(task, intel_prefix, threads=1), "island")
    shared = decode_record(run_map_task(task, intel_prefix, threads=2), "island")
    uneven = decode_record(run_map_task(task, intel_prefix, threads=3), "island")
    for name in ("poses", "accumulated", "trajectories", "tables", "tiles", "calibration"):
        np.testing.assert_array_equal(alone[1][name], shared[1][name])
        np.testing.assert_array_equal(alone[1][name], uneven[1][name])
    # The local backend gives a lone task both cores as threads: still the same run.
    pooled = run_mapping(intel_prefix, config, get_backend("local", workers=2))
    np.testing.assert_array_equal(pooled.trajectory[:, 1:], alone[1]["trajectories"][0])


def test_each_island_of_the_next_pass_continues_its_odometry_calibration(intel_prefix):
    config = SlamConfig(**SMALL, passes=2)
    islands = [run_map_task(task, intel_prefix) for task in plan_first_pass(config, 60)]
    learnt = [decode_record(island, "island")[1]["calibration"] for island in islands]
    assert not np.array_equal(learnt[0], learnt[1])  # each island learns its own
    next_tasks = next_pass_tasks(run_reduce(islands))
    for task, calibration in zip(next_tasks, learnt, strict=True):
        np.testing.assert_array_equal(
            decode_record(task, "map_task")[1]["calibration"], calibration
        )
    # The second pass starts from there: its estimate has seen both windows.
    meta, _ = decode_record(run_map_task(next_tasks[0], intel_prefix), "island")
    first_meta, _ = decode_record(islands[0], "island")
    assert meta["odometry_calibration"] != first_meta["odometry_calibration"]


def test_the_result_has_one_pose_per_scan_and_a_report(intel_prefix):
    counted = []
    result = run_mapping(
        intel_prefix, SlamConfig(**SMALL), get_backend("local", workers=1), counted.append
    )
    np.testing.assert_array_equal(result.trajectory[:, 0], intel_prefix.stamps())
    assert sum(counted) == 60 * 2  # every scan, once per island
    report = result.report
    assert report["scans"] == 60 and report["particles"] == 4
    assert len(report["neff_history"][0]) == 2 and len(report["neff_history"][0][0]) == 60
    assert report["peak_rss_mib"] > 0 and report["wall_seconds"]["mapping"] > 0
    assert result.log_odds.shape == result.geometry.shape
    assert (result.log_odds > 0).any() and (result.log_odds < 0).any()


def test_faithful_mode_is_one_particle_per_map_task_without_resampling(intel_prefix):
    config = SlamConfig(mode="faithful", particles=3, resolution=0.1, seed=1)
    tasks = plan_first_pass(config, len(intel_prefix))
    assert len(tasks) == 3
    islands = [run_map_task(task, intel_prefix) for task in tasks]
    for record in islands:
        meta, arrays = decode_record(record, "island")
        assert len(arrays["poses"]) == 1 and meta["resample_count"] == 0
    meta, arrays = decode_record(run_reduce(list(reversed(islands))), "reduction")
    accumulated = [decode_record(r, "island")[1]["accumulated"][0] for r in islands]
    assert meta["best"]["island"] == int(np.argmax(accumulated))
    assert arrays["trajectory"].shape == (60, 3)


def test_the_reducer_needs_every_island(intel_prefix):
    tasks = plan_first_pass(SlamConfig(**SMALL), len(intel_prefix))
    with pytest.raises(ValueError, match=r"islands 0\.\.1"):
        run_reduce([run_map_task(tasks[1], intel_prefix)])


def test_records_round_trip_and_reject_strangers():
    record = encode_record({"kind": "island", "x": [1, 2]}, {"maps": np.ones((2, 3), np.int8)})
    meta, arrays = decode_record(record, "island")
    assert meta["x"] == [1, 2] and arrays["maps"].dtype == np.int8
    with pytest.raises(RecordError, match="expected a 'map_task' record"):
        decode_record(record, "map_task")
    with pytest.raises(RecordError, match="not a DAvinCi task record"):
        decode_record(b"PK\x03\x04 garbage", "island")


def test_a_task_refuses_a_stream_it_was_not_planned_for(intel_prefix):
    task = plan_first_pass(SlamConfig(**SMALL), 61)[0]
    with pytest.raises(ValueError, match="planned for 61 scans"):
        run_map_task(task, intel_prefix)
