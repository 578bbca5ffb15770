"""The odometry motion model (Table 5.6): exact without noise, the right spread with it."""

import numpy as np

from davinci.slam.motion import odometry_deltas, sample_motion_model_odometry


def test_without_noise_the_particle_moves_exactly_as_odometry_in_its_own_frame():
    previous, current = np.array([1.0, 2.0, 0.3]), np.array([1.5, 2.8, 1.1])
    # A particle at the origin facing +x sees the same motion expressed in its own frame.
    pose = np.array([[0.0, 0.0, 0.3]])
    moved = sample_motion_model_odometry(
        odometry_deltas(previous, current), pose, (0, 0, 0, 0), np.random.default_rng(0)
    )
    np.testing.assert_allclose(moved[0], [0.5, 0.8, 1.1], atol=1e-12)


def test_reverse_driving_is_a_negative_translation_not_two_half_turns():
    rot1, trans, rot2 = odometry_deltas(np.array([0.0, 0.0, 0.0]), np.array([-1.0, 0.0, 0.0]))
    assert (rot1, trans, rot2) == (0.0, -1.0, 0.0)


def test_a_millimetre_step_is_a_turn_on_the_spot():
    # Intel scan 254 -> 255: the robot turns 0.52 rad and the odometry creeps 1 mm sideways.
    rot1, trans, rot2 = odometry_deltas(np.array([0.0, 0.0, 0.0]), np.array([0.0006, 0.0008, 0.52]))
    assert rot1 == 0.0 and abs(trans - 0.001) < 1e-12 and rot2 == 0.52


def test_translation_noise_has_the_variance_of_table_5_6():
    rng = np.random.default_rng(1)
    poses = np.zeros((20000, 3))
    # Straight 1 m: rot1 = rot2 = 0, so trans_hat ~ N(1, alpha3 * 1^2) and rot ~ N(0, alpha2).
    moved = sample_motion_model_odometry((0.0, 1.0, 0.0), poses, (0.0, 0.0004, 0.01, 0.0), rng)
    travelled = np.hypot(moved[:, 0], moved[:, 1])
    assert abs(travelled.mean() - 1.0) < 0.003
    assert abs(travelled.std() - 0.1) < 0.003
    # theta = rot1_hat + rot2_hat, two independent N(0, 0.0004) draws.
    assert abs(moved[:, 2].std() - np.sqrt(2 * 0.0004)) < 0.001


def test_same_seed_same_samples():
    deltas = odometry_deltas(np.zeros(3), np.array([0.5, 0.1, 0.2]))
    args = (deltas, np.zeros((5, 3)), (0.04, 0.01, 0.01, 0.04))
    first = sample_motion_model_odometry(*args, np.random.default_rng(7))
    second = sample_motion_model_odometry(*args, np.random.default_rng(7))
    np.testing.assert_array_equal(first, second)
