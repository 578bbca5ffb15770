"""Every knob of a FastSLAM run in one frozen, serialisable record (it travels in task records)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace
from typing import Any

MODES = ("rbpf", "faithful")


def config_from_dict(cls: type, values: dict[str, Any], what: str) -> Any:
    """A frozen config dataclass from its ``to_dict()`` (as a task record carries it, JSON lists
    for its tuples); ValueError naming any key it does not know."""
    unknown = set(values) - {f.name for f in fields(cls)}
    if unknown:
        raise ValueError(f"unknown {what} config keys: {sorted(unknown)}")
    return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in values.items()})


@dataclass(frozen=True)
class SlamConfig:
    """Parameters of a run; the defaults are GMapping's ROS defaults translated to our models.

    ``mode="rbpf"``: islands of particles with a scan-matched proposal and adaptive resampling.
    ``mode="faithful"``: the DAvinCi paper's scheme, one particle per map task, odometry proposal,
    map-correlation weights, no resampling, one pass; ``tasks`` and ``passes`` are then ignored.
    """

    mode: str = "rbpf"
    particles: int = 30
    tasks: int = 1
    """Map tasks (islands) per pass. One island keeps all particles resampling together: on
    Intel two islands of 15 left a heavier ATE tail (max 0.296 m over 24 seeds, against 0.128 m
    for one of 30; docs/slam.md). The local backend shares a lone task's particles between the
    cores as threads; more tasks spread a run over a cluster's nodes."""
    passes: int = 1
    seed: int = 0
    resolution: float = 0.05
    """Metres per cell, the one default of the CLI, the server and the demo: every accuracy figure
    in docs/slam.md is at 0.05 m (GMapping's delta); 0.10 m is for quick looks."""
    size: tuple[int, int] | None = None
    """Grid width x height in cells, centred on the first pose; None = grow with the data."""

    # Odometry motion model (Table 5.6), variances: alpha1 rot<-rot, alpha2 rot<-trans,
    # alpha3 trans<-trans, alpha4 trans<-rot.
    alphas: tuple[float, float, float, float] = (0.01, 0.0025, 0.0025, 0.01)
    """Half GMapping's standard deviations per unit of motion (stt srt srr str 0.2 0.2 0.1 0.1,
    squared: 0.04 0.01 0.01 0.04), which is what a SICK-era differential drive measures: on Intel
    the raw odometry departs from the reference path by 3.5 deg and 0.053 m rms per scan, which
    these model as 3.1 deg and 0.054 m (GMapping's: 6.2 deg, 0.108 m). Every particle hill-climbs
    from its motion sample, so a spread twice too wide only scatters them over the matcher's local
    optima: ATE over 24 seeds 0.045-0.128 m with GMapping's, 0.060-0.096 m with these
    (docs/slam.md). These are the random part; the systematic part (scale, drift) is learnt
    online (``odometry_calibration``). Set them for another robot with ``--odometry-noise``."""

    odometry_calibration: bool = True
    """Learn the odometry's distance scale, turn scale and heading drift from the scan-matched
    motion as the run goes and correct the odometry with them before the motion model samples
    it (davinci.slam.odometry_calibration; rbpf mode with scan matching only)."""
    fit_motion_noise: bool = False
    """With the calibration on, sample the motion model with alphas fitted online from the
    matched residuals (davinci.slam.motion_noise, the configured alphas its prior) instead of
    the configured ones."""

    # Inverse range-sensor model (Table 9.2) in log-odds (stored in steps of 0.1, at most 12.7),
    # and the range used for mapping.
    log_odds_hit: float = 0.9
    log_odds_miss: float = -0.1
    log_odds_limit: float = 12.0
    range_cap: float = 30.0
    """Metres: a reading beyond it is no return (raycast.beam_returns); none is traced farther."""
    no_return_range: float = 15.0
    """Metres a beam without a return clears (GMapping's usable range), stopping before any
    confident obstacle (davinci.slam.occupancy): a beam that left through a glass front or a
    doorway must not paint the outside of the building free all the way to the cap."""
    obstacle_log_odds: float = 2.0
    """A cell at least this sure of being occupied (p = 0.88; three hits, less the passes) stops
    the clearing of a beam without a return. A lower bar (any occupied cell) kept stray hits that
    such beams used to clear, and the Intel relations suffered (docs/slam.md)."""

    # Scan-matching proposal (GMapping: lstep astep iterations kernelSize sigma).
    scan_matching: bool = True
    linear_step: float = 0.05
    angular_step: float = 0.05
    refinements: int = 5
    """Step halvings of the hill climb (GMapping's iterations). Each of the last ones costs some
    13 % of the matcher's scores, but fewer lost accuracy: 4 kept Intel's 30-particle seeds 0-9
    (ATE 0.057-0.092 m) but took the 100-particle run to ATE 0.40 m (0.069 m with 5), 3 lost
    seed 8 (ATE 0.133 m), 2 the rotations (0.53-0.56 deg; docs/slam.md)."""
    sparse_halvings: int = 0
    """The last this many step halvings of the hill climb score every second beam only. The last
    2 cut the matcher's time by 11 %, the last 3 by 20 %, but both lost accuracy: with 3 the
    suite passed 33 of 40 runs against 35, Intel semi-real relations 0.019 -> 0.026 m (median of
    5 seeds); with 2 Intel seed 0 failed (docs/slam.md, session 6). So none by default."""
    irls_halvings: int = 0
    """The last this many step halvings of the hill climb replaced by up to ``irls_iterations``
    iteratively reweighted least-squares steps on the same score (scan_matcher.irls_refine:
    weighted Procrustes to each beam's nearest mean hit, weights exp(-d^2 / sigma), a step kept
    only if it raises the score). 2 cut a run's CPU by 22 %, 1 by 6 %, but neither kept the
    accuracy: the suite passed 33 and 34 of 40 runs against 35, Intel seed 0 lost both times
    (docs/slam.md, "Against GMapping", session 7). So none by default."""
    irls_iterations: int = 5
    """At most this many candidate poses scored by those IRLS steps (an over-relaxed step, or
    a backed-off one after a rejection, is one each)."""
    kernel_size: int = 1
    match_sigma: float = 0.005
    """m^2 in the matcher's exp(-d^2 / sigma) per beam. GMapping's 0.05 m^2 is nearly flat over a
    cell (exp(-0.05) at 5 cm); matched against exact mean hit positions, 0.005 m^2 halves the
    Intel relation error (0.037-0.052 -> 0.020-0.024 m, 0.53-0.72 -> 0.44-0.50 deg, 5 seeds)."""
    beam_skip: int = 0
    """Beams skipped between two scored while hill climbing (GMapping's lskip); weights always
    use every beam. 1 cuts CPU time by a third at some accuracy (docs/slam.md)."""
    motion_prior_gain: float = 1.0
    """How much the scan matcher's climb weighs the motion model against the match score: it
    maximises score - gain * (the Gaussian motion prior's negative log density around the
    particle's motion sample; motion.motion_prior_weights), the product of the two that the
    improved proposal is (Grisetti et al. 2007, Sec. IV). Near its peak the score falls like a
    log-likelihood of beams with 5 cm noise (exp(-d^2 / sigma) ~ 1 - d^2 / sigma, sigma 0.005
    m^2), so 1 weighs the two as Bayes would were the beams independent. Where the scan sees the
    motion, the beams outweigh the prior; along a bare corridor, where the score is flat but for
    the grazing beams' pull back towards the last scans' hits, the prior holds the particle to
    its odometry. 0 (the climb alone, as GMapping) shrank the suite's corridor by up to 2 % even
    with perfect odometry (docs/slam.md, "The motion prior in the climb")."""
    proposal_sigma_xy: float = 0.0
    proposal_sigma_theta: float = 0.0
    """Gaussian spread sampled around the matched pose (0: the match itself, as GMapping)."""

    # Likelihood field weights (Table 6.3 with GMapping's lsigma and ogain).
    likelihood_sigma: float = 0.075
    null_log_likelihood: float = -0.5
    observation_gain: float = 3.0

    resample_threshold: float = 0.5
    """Resample when N_eff < resample_threshold * N (Doucet et al. 2000's adaptive resampling;
    N/2 as in Grisetti et al. 2007, Sec. IV-B, and GMapping), with low variance (Table 4.4).
    0.3 resampled a third less often on Intel semi-real but kept no more lineages and lost ATE on
    all five seeds (summed 0.335 -> 0.415 m; docs/slam.md, Session 6)."""

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {self.mode!r}")
        for name in ("particles", "tasks", "passes"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        if len(self.alphas) != 4 or min(self.alphas) < 0:
            raise ValueError(f"alphas must be 4 variances >= 0, got {self.alphas}")
        if not 0 <= self.sparse_halvings <= self.refinements:
            raise ValueError(
                f"sparse_halvings must be in [0, refinements = {self.refinements}], "
                f"got {self.sparse_halvings}"
            )
        if not 0 <= self.irls_halvings <= self.refinements:
            raise ValueError(
                f"irls_halvings must be in [0, refinements = {self.refinements}], "
                f"got {self.irls_halvings}"
            )
        if self.irls_iterations < 1:
            raise ValueError(f"irls_iterations must be >= 1, got {self.irls_iterations}")
        if self.irls_halvings and self.sparse_halvings:
            raise ValueError(
                "irls_halvings and sparse_halvings both replace the climb's last halvings: "
                f"set one of them, got {self.irls_halvings} and {self.sparse_halvings}"
            )
        if self.beam_skip < 0:
            raise ValueError(f"beam_skip must be >= 0, got {self.beam_skip}")
        if not self.motion_prior_gain >= 0:
            raise ValueError(f"motion_prior_gain must be >= 0, got {self.motion_prior_gain}")
        if not 0 < self.no_return_range <= self.range_cap:
            raise ValueError(
                f"no_return_range must be in (0, range_cap = {self.range_cap}] m, "
                f"got {self.no_return_range}"
            )
        if self.resolution <= 0:
            raise ValueError(f"resolution must be > 0 m, got {self.resolution}")
        if self.size is not None and min(self.size) < 2:
            raise ValueError(f"size must be at least 2x2 cells, got {self.size}")

    @property
    def island_count(self) -> int:
        """Map tasks per pass: one per particle in faithful mode, else ``tasks`` (<= particles)."""
        return self.particles if self.mode == "faithful" else min(self.tasks, self.particles)

    @property
    def sparse_from(self) -> int:
        """The hill climb's first step halving on every second beam (refinements + 1: none)."""
        return self.refinements + 1 - self.sparse_halvings

    @property
    def pass_count(self) -> int:
        return 1 if self.mode == "faithful" else self.passes

    def island_sizes(self) -> list[int]:
        """Particles per island: as even as possible, the first islands take the remainder."""
        count = self.island_count
        base, extra = divmod(self.particles, count)
        return [base + (1 if index < extra else 0) for index in range(count)]

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> SlamConfig:
        return config_from_dict(cls, values, "SLAM")

    def with_changes(self, **changes: Any) -> SlamConfig:
        return replace(self, **changes)
