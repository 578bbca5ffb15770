"""The motion model's noise fitted online from matched residuals (davinci.slam.motion_noise)."""

import numpy as np
import pytest

from davinci.slam.config import SlamConfig
from davinci.slam.island import Island, IslandFilter
from davinci.slam.motion_noise import BOUND, MotionNoiseFit, regressors

CONFIGURED = (0.01, 0.0025, 0.0025, 0.01)


def drive(fit, steps, true_alphas, rng, matcher_std=0.001, slip_every=0):
    """Feed ``fit`` residuals of a robot whose odometry noise is Table 5.6's with
    ``true_alphas``, seen by a matcher to ``matcher_std``; every ``slip_every``-th step a slip
    reports 30 % more translation."""
    for step in range(steps):
        trans = rng.uniform(0.05, 0.3)
        turning = rng.random() < 0.3
        rot1, rot2 = rng.normal(0.0, 0.4 if turning else 0.02, 2)
        odometry = (rot1, trans, rot2)
        variances = regressors(odometry, true_alphas).sum(axis=1)
        residuals = rng.normal(0.0, np.sqrt(variances + matcher_std**2))
        if slip_every and step % slip_every == 0:
            residuals[0] += 0.3 * trans
        fit.observe(odometry, CONFIGURED, residuals, np.full(2, 1 / matcher_std**2))


def test_the_configured_alphas_stand_until_there_is_evidence():
    fit = MotionNoiseFit.unfitted()
    assert fit.alphas(CONFIGURED) == pytest.approx(CONFIGURED)
    fit.observe((0.0, 0.2, 0.0), CONFIGURED, np.array([0.05, 0.0]), np.zeros(2))
    assert fit.alphas(CONFIGURED) == pytest.approx(CONFIGURED)


@pytest.mark.parametrize("factor", [0.5, 2.0])
def test_recovers_noise_smaller_or_larger_than_configured(factor):
    true = tuple(factor * a for a in CONFIGURED)
    fit, rng = MotionNoiseFit.unfitted(), np.random.default_rng(1)
    drive(fit, 4000, true, rng)
    np.testing.assert_allclose(fit.alphas(CONFIGURED), true, rtol=0.25)


def test_slips_move_the_fit_a_bounded_amount_and_it_stays_within_bounds():
    rng = np.random.default_rng(2)
    clean, slipping = MotionNoiseFit.unfitted(), MotionNoiseFit.unfitted()
    drive(clean, 3000, CONFIGURED, rng)
    drive(slipping, 3000, CONFIGURED, rng, slip_every=50)
    # A 30 % slip is 6 standard deviations of a 5 % translation noise: unclipped its squared
    # residual alone would add 36 / 50 = 0.7 to the translation factor.
    assert slipping.factors[2] < clean.factors[2] + 0.25
    huge = MotionNoiseFit.unfitted()
    drive(huge, 3000, tuple(100 * a for a in CONFIGURED), rng)
    assert max(huge.factors) == pytest.approx(BOUND)


def test_the_state_round_trips_through_an_array():
    fit = MotionNoiseFit.unfitted()
    drive(fit, 50, CONFIGURED, np.random.default_rng(3))
    restored = MotionNoiseFit.from_array(fit.to_array())
    np.testing.assert_array_equal(restored.factors, fit.factors)
    with pytest.raises(ValueError, match="12 values"):
        MotionNoiseFit.from_array(np.zeros(4))


def test_the_filter_samples_with_the_fitted_alphas_only_when_asked():
    island = Island.starting_at(np.zeros(3), 4)
    fit = MotionNoiseFit.unfitted()
    drive(fit, 2000, tuple(0.5 * a for a in CONFIGURED), np.random.default_rng(4))
    island.calibration.noise = fit
    fitted = fit.alphas(CONFIGURED)
    for asked, expected in ((True, fitted), (False, CONFIGURED)):
        config = SlamConfig(alphas=CONFIGURED, fit_motion_noise=asked)
        island_filter = IslandFilter(island, config, 30.0, np.zeros(3), np.random.default_rng(0))
        assert island_filter.motion_alphas == pytest.approx(expected)
    assert fitted != pytest.approx(CONFIGURED)
