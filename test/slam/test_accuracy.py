"""Accuracy on real data and on simulated loops with ground truth (the issue's thresholds).

Intel at 0.05 m (GMapping's resolution), 30 particles, rbpf, every scan: the Kümmerle relations
and ATE against intel-reference.txt. Issue target: <= 0.035 m, <= 0.6 deg, ATE <= 0.12 m (GMapping
0.027-0.033 m, 0.50-0.58 deg, ATE 0.07-0.11 m). Measured with the defaults (one island of 30),
seeds 0-3: 0.018 m, 0.34-0.39 deg, ATE 0.055-0.068 m (with the free-cell test 2.5 cells back
instead of 3.5: 0.018-0.020 m, 0.35-0.39 deg, ATE 0.054-0.079 m; docs/slam.md).

Simulator: each world's loop with strong odometry drift (10-18 m at the end), ATE against the
simulator's ground truth at 0.05 m: corridor loop 0.027 m, office 0.064 m, warehouse 0.023 m
measured (docs/simulator.md).
"""

import numpy as np
import pytest
from testpaths import INTEL_LOG, INTEL_REFERENCE, INTEL_RELATIONS

from davinci.backends import get_backend
from davinci.eval import ate_rmse, load_relations, relation_errors
from davinci.io import open_scan_stream
from davinci.io.trajectory import read_trajectory
from davinci.pipeline.single import run_mapping
from davinci.sim import simulate
from davinci.slam.config import SlamConfig


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_intel_rbpf_30_particles_matches_gmapping(seed):
    stream = open_scan_stream(INTEL_LOG)
    config = SlamConfig(particles=30, resolution=0.05, seed=seed)
    result = run_mapping(stream, config, get_backend("local"))
    relations = relation_errors(result.trajectory, load_relations(INTEL_RELATIONS))
    ate = ate_rmse(result.trajectory, read_trajectory(INTEL_REFERENCE))
    assert relations.count == 92
    assert relations.trans_mean <= 0.035
    assert relations.rot_mean_deg <= 0.6
    assert ate.rmse <= 0.12


@pytest.mark.parametrize(("world", "seed"), [("corridor-loop", 3), ("office", 3), ("warehouse", 2)])
def test_simulated_loop_with_strong_drift_closes_on_ground_truth(world, seed):
    simulation = simulate(world, seed, drift=4.0)
    odometry = np.column_stack([simulation.stream.stamps(), simulation.stream.odom_poses()])
    assert ate_rmse(odometry, simulation.truth).rmse > 1.0  # the odometry really drifts
    config = SlamConfig(particles=30, resolution=0.05, seed=0)
    result = run_mapping(simulation.stream, config, get_backend("local"))
    assert ate_rmse(result.trajectory, simulation.truth).rmse <= 0.10
