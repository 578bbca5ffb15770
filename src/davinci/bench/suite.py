"""The SLAM benchmark suite the defaults are chosen on: buildings and robots the engine was never
tuned on, each with ground truth, the project and the GMapping baseline side by side (issue 13).

Cases are simulated buildings of different shapes (a long featureless corridor, an open hall,
identical rooms, a loop over 150 m, an office, a warehouse) driven with faulty odometry (scale
error 1-3 %, heading drift, wheel slip, bumps) and a laser whose noise grows with range and whose
beams clutter cuts short; and semi-real cases, the real scans of Intel and fr079 with odometry
synthesised from their corrected poses with the same faults. For every case and seed the suite
writes a CARMEN log, runs ``davinci map`` and then GMapping on it (one after the other, never at the
same time), and scores both: ATE after the best rigid alignment, the Kümmerle relations (rule-made
from the ground truth, intel.relations for Intel), wall and CPU seconds and peak PSS.

``python -m davinci.bench.suite --cases corridor,hall --seeds 0,1`` prints the tables (see
``--help``); ``python -m davinci.bench davinci.bench.suite`` is the full make-bench run.
Generated logs and GMapping's results are cached (``--cache``, default ~/.cache/davinci-suite) by
case, seed and parameters, GMapping's also by its source hash, so re-measuring the project alone
is fast.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import shutil
import statistics
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

from davinci.bench import gmapping
from davinci.bench.slam import DATASETS, INTEL_LOG, davinci_command, run_measured
from davinci.bench.truth_relations import ground_truth_relations, write_relations
from davinci.eval import ate_rmse, load_relations, relation_errors, similarity_scale
from davinci.eval.poses import match_stamps
from davinci.io import open_scan_stream
from davinci.io.carmen import DEFAULT_MAX_RANGE, write_carmen
from davinci.io.stream import Scan, ScanStream
from davinci.io.trajectory import read_trajectory, write_trajectory
from davinci.maps.map_server import read_map_server
from davinci.maps.render import render_png
from davinci.sim import BeamNoise, OdometryErrors, simulate
from davinci.sim.semireal import with_synthetic_odometry
from davinci.team.se2 import transform_points

ROOT = Path(__file__).resolve().parents[3]
SHARED = ROOT.parent / "shared" / "datasets"
FR079_LOG = SHARED / "fr079" / "freiburg-079-corrected.log.gz"
DEFAULT_CACHE = Path(
    os.environ.get("DAVINCI_SUITE_CACHE", Path.home() / ".cache" / "davinci-suite")
)
DEFAULT_OUT = ROOT / "out" / "suite"
PARTICLES, RESOLUTION = 30, 0.05
BENCH_SEEDS = (0, 1, 2, 3, 4)
ATE_FLOOR = 0.05
"""Metres: the ATE target is at most GMapping's ATE on the case or this, whichever is larger."""
CACHE_FORMAT = 1
"""Bumped when the cached files' layout changes."""


def faulty_odometry(scale: float, drift: float) -> OdometryErrors:
    """Wheel odometry with a systematic ``scale`` error and ``drift`` rad/m heading drift, a 1 %
    turn error, Table 5.6 noise, a 0.3 m wheel slip every 50 m and a bump (4 cm, 1.5 deg) every
    100 m on average."""
    return OdometryErrors(
        scale_error=scale,
        turn_scale_error=0.01,
        heading_drift=drift,
        slip_rate=0.02,
        slip_length=1.0,
        slip_fraction=0.3,
        bump_rate=0.01,
        bump_translation=0.04,
        bump_rotation=math.radians(1.5),
    )


EXACT_ODOMETRY = OdometryErrors(
    scale_error=0.0,
    turn_scale_error=0.0,
    heading_drift=0.0,
    alpha1=0.0,
    alpha2=0.0,
    alpha3=0.0,
    alpha4=0.0,
)
"""Odometry that reports the true motion: no systematic error, no noise, no slip, no bump."""


FAULTS_TEXT = (
    "odometry with the case's scale error and heading drift, a 1 % turn error, Probabilistic "
    "Robotics Table 5.6 noise, a 0.3 m wheel slip every 50 m and a bump (4 cm, 1.5 deg) every "
    "100 m on average; simulated lasers (180 beams, 30 m) with noise 1 cm + 0.2 % of the range, "
    "2 % short readings and 1.5 unmodelled obstacles 0.4 m wide within 6 m per scan; semi-real "
    "cases keep their real scans."
)

CLUTTERED_LASER = BeamNoise(
    sigma=0.01, sigma_per_metre=0.002, p_short=0.02, clutter_objects=1.5, clutter_size=0.4
)
"""Range noise 1 cm + 0.2 % of the range, four times the default single short readings, and 1.5
unmodelled obstacles 0.4 m wide within 6 m per scan."""


def _odometry_text(errors: OdometryErrors) -> str:
    drift = math.degrees(errors.heading_drift)
    return f"odometry scale error {errors.scale_error:+.1%}, heading drift {drift:+.2f} deg/m"


@dataclass(frozen=True)
class CaseData:
    """One case at one seed, on disk: the log both systems map, its ground truth, relations."""

    log: Path
    truth: Path
    relations: Path
    scans: int


@dataclass(frozen=True)
class SimulatedCase:
    """A simulated building driven once round its route."""

    name: str
    world: str
    odometry: OdometryErrors
    beam_noise: BeamNoise = CLUTTERED_LASER
    scan_period: float = 0.4

    @property
    def description(self) -> str:
        return f"simulated {self.world} world, {_odometry_text(self.odometry)}"

    def stream_and_truth(self, seed: int) -> tuple[ScanStream, np.ndarray, Path | None]:
        """The scans with faulty odometry, the (N, 4) truth, and no relations file (rule-made)."""
        run = simulate(
            self.world,
            seed,
            odometry=self.odometry,
            beam_noise=self.beam_noise,
            scan_period=self.scan_period,
        )
        return carmen_no_return(run.stream), run.truth, None


@dataclass(frozen=True)
class SemiRealCase:
    """A real log's scans with odometry synthesised from its corrected poses."""

    name: str
    log: Path
    odometry: OdometryErrors
    reference: Path | None = None
    """Ground truth file (``t x y theta`` per scan); None: the log's own (corrected) poses."""
    relations: Path | None = None
    """Relations file; None: rule-made from the ground truth."""
    every: int = 1
    """Keep every this many scans (a long log made affordable)."""

    @property
    def description(self) -> str:
        thinned = f", every {self.every}th scan" if self.every > 1 else ""
        return f"real scans of {self.log.name}{thinned}, {_odometry_text(self.odometry)}"

    def stream_and_truth(self, seed: int) -> tuple[ScanStream, np.ndarray, Path | None]:
        stream = open_scan_stream(self.log)
        stream = replace(stream, scans=stream.scans[:: self.every])
        stamps = stream.stamps()
        if self.reference is None:
            truth = np.column_stack([stamps, stream.odom_poses()])
        else:
            reference = read_trajectory(self.reference)
            partner = match_stamps(stamps, reference[:, 0], 1e-3)
            if (partner < 0).any():
                raise ValueError(f"{self.reference}: no pose for {int((partner < 0).sum())} scans")
            truth = np.column_stack([stamps, reference[partner, 1:]])
        rng = np.random.default_rng(seed)
        return with_synthetic_odometry(stream, truth, self.odometry, rng), truth, self.relations


Case = SimulatedCase | SemiRealCase

CASES: dict[str, Case] = {
    case.name: case
    for case in (
        SimulatedCase("corridor", "long-corridor", faulty_odometry(0.02, 0.001)),
        SimulatedCase("hall", "hall", faulty_odometry(-0.015, 0.002)),
        SimulatedCase("rooms", "repeated-rooms", faulty_odometry(0.01, -0.0015)),
        SimulatedCase("loop", "big-loop", faulty_odometry(-0.03, 0.001)),
        SimulatedCase("office", "office", faulty_odometry(0.025, -0.001)),
        SimulatedCase("warehouse", "warehouse", faulty_odometry(-0.02, 0.0015)),
        SemiRealCase(
            "intel",
            INTEL_LOG,
            faulty_odometry(0.015, 0.001),
            reference=DATASETS / "intel-reference.txt",
            relations=DATASETS / "intel.relations",
        ),
        SemiRealCase("fr079", FR079_LOG, faulty_odometry(-0.02, -0.001), every=4),
    )
}
"""The suite's cases by name: six simulated buildings, two semi-real logs."""


def with_exact_odometry(case: Case) -> Case:
    """``case`` with odometry that is its ground truth (named ``NAME-exact``): how close the
    filters come to a truth when their prior is perfect, the floor of what its ATE can tell
    apart (docs/slam.md, "What the semi-real truths can measure")."""
    return replace(case, name=f"{case.name}-exact", odometry=EXACT_ODOMETRY)


def carmen_no_return(stream: ScanStream) -> ScanStream:
    """``stream`` with "no return" written as CARMEN's 80 m, which both systems read as such
    (GMapping's FLASER reader knows no other maximum range)."""
    scans = [
        Scan(s.stamp, np.where(s.ranges >= stream.max_range, DEFAULT_MAX_RANGE, s.ranges), s.angles,
             s.odom_pose)
        for s in stream
    ]  # fmt: skip
    return replace(stream, scans=scans, max_range=DEFAULT_MAX_RANGE)


def _digest(*parts: object) -> str:
    return hashlib.sha256(repr(parts).encode()).hexdigest()[:16]


def _generator_hash() -> str:
    """Hash of the code that generates a case's files (simulator, relations rule, log writer)."""
    package = Path(__file__).resolve().parents[1]
    files = [
        *sorted((package / "sim").glob("*.py")),
        package / "bench" / "truth_relations.py",
        package / "io" / "carmen.py",
    ]
    return _digest(*(path.read_bytes() for path in files))


def case_data(case: Case, seed: int, cache: Path, scans: int | None = None) -> CaseData:
    """The case's log, truth and relations at ``seed`` (the first ``scans`` only if given),
    generated once into ``cache`` and reused while case, seed and generator are the same."""
    key = _digest(CACHE_FORMAT, case, seed, scans, _generator_hash())
    folder = cache / "logs" / f"{case.name}-s{seed}-{key}"
    data = CaseData(folder / "log.clf", folder / "truth.txt", folder / "relations.txt", 0)
    if (folder / "done.json").is_file():
        count = json.loads((folder / "done.json").read_text())["scans"]
        return replace(data, scans=count)
    stream, truth, relations = case.stream_and_truth(seed)
    if scans is not None:
        stream, truth = stream[:scans], truth[:scans]
    folder.mkdir(parents=True, exist_ok=True)
    write_carmen(data.log, stream)
    write_trajectory(data.truth, truth, f"ground truth of suite case {case.name}, seed {seed}")
    if relations is None:
        write_relations(data.relations, ground_truth_relations(truth))
    else:
        shutil.copyfile(relations, data.relations)
    (folder / "done.json").write_text(json.dumps({"scans": len(stream)}))
    return replace(data, scans=len(stream))


@dataclass
class Score:
    """One system's run on one case and seed."""

    ate: float
    trans: float
    rot: float
    relations: int
    wall: float
    cpu: float
    memory: float
    """Peak total PSS of the process tree, MiB."""
    cached: bool = False
    """True when GMapping's figures come from an earlier run (not measured in this one)."""
    scale_error: float = math.nan
    """The similarity fit's scale of the path onto the truth, less 1: > 0, the map came out that
    fraction too small (docs/slam.md, "Why the maps came out small"); NaN in older results."""

    @classmethod
    def of(cls, trajectory: np.ndarray, data: CaseData, measured: dict) -> Score:
        truth = read_trajectory(data.truth)
        ate = ate_rmse(trajectory, truth)
        relations = relation_errors(trajectory, load_relations(data.relations))
        return cls(
            ate.rmse,
            relations.trans_mean,
            relations.rot_mean_deg,
            relations.count,
            measured["wall"],
            measured["cpu"],
            measured["total_memory"],
            scale_error=similarity_scale(trajectory, truth) - 1,
        )


@dataclass
class Result:
    case: str
    seed: int
    scans: int
    project: Score
    gmapping: Score | None = None
    png: Path | None = None

    def meets_target(self) -> bool | None:
        """Issue 13's target: ATE <= max(GMapping's, ATE_FLOOR), relations <= GMapping's."""
        if self.gmapping is None:
            return None
        ours, theirs = self.project, self.gmapping
        return (
            ours.ate <= max(theirs.ate, ATE_FLOOR)
            and ours.trans <= theirs.trans
            and ours.rot <= theirs.rot
        )


@dataclass(frozen=True)
class Settings:
    particles: int = PARTICLES
    resolution: float = RESOLUTION
    cache: Path = DEFAULT_CACHE
    out: Path = DEFAULT_OUT
    gmapping: str = "cached"
    """"cached" (run it unless cached), "fresh" (always run it: same-run timings) or "off"
    (cached results only, never run it)."""
    scans: int | None = None
    extra: tuple[str, ...] = field(default_factory=tuple)
    """Further ``davinci map`` options (a change being evaluated)."""
    exact_odometry: bool = False
    """Run every case with_exact_odometry instead of its faulty odometry."""


def run_project(data: CaseData, seed: int, out: Path, settings: Settings) -> Score:
    """``davinci map`` on the case's log in a fresh process, scored."""
    command = davinci_command(
        "map",
        str(data.log),
        "-o",
        str(out),
        "--particles",
        str(settings.particles),
        "--resolution",
        str(settings.resolution),
        "--seed",
        str(seed),
        *settings.extra,
    )
    measured = run_measured(command)
    return Score.of(read_trajectory(out / "trajectory.txt"), data, measured)


def run_gmapping(data: CaseData, seed: int, settings: Settings) -> tuple[Score, np.ndarray] | None:
    """GMapping on the case's log (or its cached result): its score and path; None if it is off
    and nothing is cached."""
    folder = settings.cache / "gmapping-results" / gmapping.source_hash()
    log_hash = hashlib.sha256(data.log.read_bytes()).hexdigest()
    key = _digest(log_hash, settings.particles, settings.resolution, seed)
    path, figures = folder / f"{key}.txt", folder / f"{key}.json"
    cached = figures.is_file() and settings.gmapping != "fresh"
    if cached:
        measured = json.loads(figures.read_text())
    elif settings.gmapping == "off":
        return None
    else:
        binary = gmapping.build(settings.cache)
        folder.mkdir(parents=True, exist_ok=True)
        command = gmapping.gmapping_command(
            binary, data.log, path, settings.particles, settings.resolution, seed
        )
        measured = run_measured(command, path.with_suffix(".log"))
        figures.write_text(json.dumps(measured))
    trajectory = read_trajectory(path)
    return replace(Score.of(trajectory, data, measured), cached=cached), trajectory


def moved_onto(trajectory: np.ndarray, frame: np.ndarray) -> np.ndarray:
    """``trajectory`` moved by the rigid transform that best lays it onto ``frame``."""
    alignment = np.array(ate_rmse(trajectory, frame).alignment)
    moved = trajectory.copy()
    moved[:, 1:3] = transform_points(alignment, trajectory[:, 1:3])
    return moved


def render_case(path: Path, project_out: Path, others: Sequence[np.ndarray]) -> Path:
    """The project's map with its path (red), GMapping's (blue) and the truth (green) on it,
    the other two laid onto the project's map frame by their best rigid alignment."""
    ours = read_trajectory(project_out / "trajectory.txt")
    paths = [ours, *(moved_onto(other, ours) for other in others)]
    return render_png(path, read_map_server(project_out / "map.yaml"), paths)


def run_one(case: Case, seed: int, settings: Settings) -> Result:
    """Generate (or reuse) the case's log, run the project, then GMapping, and draw the map."""
    data = case_data(case, seed, settings.cache, settings.scans)
    project_out = settings.out / f"{case.name}-s{seed}"
    project = run_project(data, seed, project_out, settings)
    baseline = run_gmapping(data, seed, settings)
    others = [baseline[1]] if baseline else []
    png = render_case(
        settings.out / f"{case.name}-s{seed}.png",
        project_out,
        [*others, read_trajectory(data.truth)],
    )
    score = baseline[0] if baseline else None
    return Result(case.name, seed, data.scans, project, score, png)


def run_suite(cases: Sequence[str], seeds: Sequence[int], settings: Settings) -> list[Result]:
    """Every case at every seed, one run at a time, with a progress bar."""
    unknown = [name for name in cases if name not in CASES]
    if unknown:
        raise ValueError(f"unknown cases {unknown}; choose from {', '.join(CASES)}")
    settings.out.mkdir(parents=True, exist_ok=True)
    results = []
    # Seed by seed, so that a run cut short still has every case at the first seeds.
    plan = [(name, seed) for seed in seeds for name in cases]
    for name, seed in tqdm(plan, desc="suite", unit="run"):
        case = with_exact_odometry(CASES[name]) if settings.exact_odometry else CASES[name]
        results.append(run_one(case, seed, settings))
        tqdm.write(run_row(results[-1]))
        (settings.out / "results.json").write_text(
            json.dumps([_as_dict(result) for result in results], indent=1, default=str)
        )
    return results


def _as_dict(result: Result) -> dict:
    row = {"case": result.case, "seed": result.seed, "scans": result.scans}
    for system in ("project", "gmapping"):
        score = getattr(result, system)
        row[system] = None if score is None else vars(score)
    row["meets_target"] = result.meets_target()
    return row


def _ratio(ours: float, theirs: float) -> str:
    return f"{ours / theirs:.2f}" if theirs > 0 else "-"


def run_row(result: Result) -> str:
    """One markdown row: a case at one seed, both systems."""
    ours, theirs = result.project, result.gmapping
    cells = [result.case, str(result.seed), str(result.scans), f"{ours.ate:.3f}",
             f"{ours.trans:.3f} / {ours.rot:.2f}", f"{ours.wall:.1f}", f"{ours.cpu:.1f}",
             f"{ours.memory:.0f}"]  # fmt: skip
    if theirs is None:
        cells += ["-"] * 7
    else:
        cached = " (cached)" if theirs.cached else ""
        cells += [f"{theirs.ate:.3f}", f"{theirs.trans:.3f} / {theirs.rot:.2f}",
                  f"{theirs.wall:.1f}{cached}", f"{theirs.cpu:.1f}", f"{theirs.memory:.0f}",
                  _ratio(ours.wall, theirs.wall), _ratio(ours.cpu, theirs.cpu)]  # fmt: skip
    target = result.meets_target()
    cells.append("-" if target is None else "yes" if target else "NO")
    return "| " + " | ".join(cells) + " |"


RUN_HEADER = (
    "| case | seed | scans | ATE m | relations m / deg | wall s | CPU s | peak MiB "
    "| GMapping ATE m | GMapping relations m / deg | GMapping wall s | GMapping CPU s "
    "| GMapping peak MiB | wall ratio | CPU ratio | target |\n" + "|---" * 16 + "|"
)


def summary_row(name: str, results: Sequence[Result]) -> str:
    """One markdown row per case over its seeds: median and worst, target held on how many."""
    ours = [r.project for r in results]
    cells = [name, str(results[0].scans), str(len(results)), _median_worst([s.ate for s in ours]),
             _relations(ours)]  # fmt: skip
    theirs = [r.gmapping for r in results if r.gmapping is not None]
    if len(theirs) == len(results):
        held = sum(bool(r.meets_target()) for r in results)
        walls = [r.project.wall / r.gmapping.wall for r in results]
        cpus = [r.project.cpu / r.gmapping.cpu for r in results]
        cells += [_median_worst([s.ate for s in theirs]), _relations(theirs),
                  f"{statistics.median(walls):.2f}", f"{statistics.median(cpus):.2f}",
                  f"{max(s.memory for s in ours):.0f} / {max(s.memory for s in theirs):.0f}",
                  f"{_median_percent(ours)} / {_median_percent(theirs)}",
                  f"{held}/{len(results)} {'yes' if held == len(results) else 'NO'}"]  # fmt: skip
    else:
        cells += ["-"] * 7
    return "| " + " | ".join(cells) + " |"


SUMMARY_HEADER = (
    "| case | scans | seeds | ATE m median / worst | relations median / worst "
    "| GMapping ATE m median / worst | GMapping relations median / worst | wall ratio "
    "| CPU ratio | peak MiB project / GMapping | map scale error median project / GMapping "
    "| target met (seeds) |\n" + "|---" * 12 + "|"
)


def _median_worst(values: Sequence[float]) -> str:
    return f"{statistics.median(values):.3f} / {max(values):.3f}"


def _median_percent(scores: Sequence[Score]) -> str:
    """The median scale error in per cent (> 0: maps too small); '-' for results without it."""
    errors = [s.scale_error for s in scores if math.isfinite(s.scale_error)]
    return f"{100 * statistics.median(errors):+.2f} %" if errors else "-"


def _relations(scores: Sequence[Score]) -> str:
    trans, rot = [s.trans for s in scores], [s.rot for s in scores]
    return (
        f"{statistics.median(trans):.3f} / {max(trans):.3f} m, "
        f"{statistics.median(rot):.2f} / {max(rot):.2f} deg"
    )


def summary_table(results: Sequence[Result]) -> str:
    names = list(dict.fromkeys(r.case for r in results))
    rows = [summary_row(name, [r for r in results if r.case == name]) for name in names]
    return "\n".join([SUMMARY_HEADER, *rows])


def runs_table(results: Sequence[Result]) -> str:
    return "\n".join([RUN_HEADER, *(run_row(r) for r in results)])


SLAM_DOC = ROOT / "docs" / "slam.md"
SLAM_DOC_BEGIN, SLAM_DOC_END = "<!-- suite table: begin -->", "<!-- suite table: end -->"


def update_slam_doc(table: str, doc: Path = SLAM_DOC) -> None:
    """Replace the suite's table between its markers in docs/slam.md."""
    text = doc.read_text()
    begin, end = text.index(SLAM_DOC_BEGIN) + len(SLAM_DOC_BEGIN), text.index(SLAM_DOC_END)
    doc.write_text(f"{text[:begin]}\n{table}\n{text[end:]}")


def bench_section(results: Sequence[Result]) -> str:
    """The suite's section of docs/benchmarks.md: what was run, the summary, every run."""
    cases = "\n".join(f"- **{case.name}**: {case.description}" for case in CASES.values())
    seeds = sorted({r.seed for r in results})
    return (
        "## SLAM suite: the project and GMapping side by side on buildings with ground truth\n\n"
        f"`python -m davinci.bench.suite` (issue 13), seeds {', '.join(map(str, seeds))}: for each "
        f"case and seed, `davinci map LOG --particles {PARTICLES} --resolution {RESOLUTION} --seed "
        f"S` (default config, every scan), then `gmapping_carmen LOG OUT {PARTICLES} {RESOLUTION} "
        f"S`, {_gmapping_provenance(results)}; ATE after the best rigid alignment against the "
        "ground truth; relations (Kümmerle) rule-made from the ground truth (scan pairs 3 s "
        "apart, every 5th scan, and every 10th return after 60 s or more within 2 m), "
        "intel.relations for Intel; wall and CPU seconds of each process tree; peak total PSS. "
        "Ratios are project / GMapping (medians over the seeds). Target (issue 13.2): ATE <= "
        f"max(GMapping's, {ATE_FLOOR} m) and relations (m and deg) <= GMapping's, per seed. Maps "
        "with the three paths (project red, GMapping blue, truth green): "
        f"`out/suite/CASE-sSEED.png`.\n\n{cases}\n\nFaults of every case: {FAULTS_TEXT}\n\n"
        f"{summary_table(results)}\n\n{_cost(results)}\n\nEvery run:\n\n{runs_table(results)}"
    )


def _gmapping_provenance(results: Sequence[Result]) -> str:
    """Whether GMapping ran beside the project or its results came from the cache: cached
    results were timed in an earlier run, at another load, so their time ratios are not
    same-run figures."""
    cached = sum(r.gmapping is not None and r.gmapping.cached for r in results)
    if not cached:
        return "one after the other in this run"
    return (
        f"one after the other, but {cached} of the {len(results)} GMapping results come from the "
        "suite's cache (an earlier run at another load: the wall and CPU ratios of those runs "
        "are not same-run figures)"
    )


def _cost(results: Sequence[Result]) -> str:
    """What the run cost, summed over its runs."""
    ours = [r.project for r in results]
    theirs = [r.gmapping for r in results if r.gmapping is not None and not r.gmapping.cached]
    return (
        f"Cost of these {len(results)} runs: the project {sum(s.wall for s in ours) / 60:.0f} min "
        f"wall ({sum(s.cpu for s in ours) / 60:.0f} min CPU), GMapping "
        f"{sum(s.wall for s in theirs) / 60:.0f} min wall ({sum(s.cpu for s in theirs) / 60:.0f} "
        "min CPU); on a loaded machine wall time is mostly waiting for the cores."
    )


def write_docs(results: Sequence[Result]) -> None:
    """The suite's section of docs/benchmarks.md and the summary table in docs/slam.md."""
    from davinci.bench.__main__ import DOC, split_sections

    section = bench_section(results)
    sections = split_sections(DOC.read_text())
    sections[section.splitlines()[0].strip()] = section
    header = DOC.read_text().split("\n## ", 1)[0].strip()
    DOC.write_text("\n\n".join([header, *sections.values()]) + "\n")
    update_slam_doc(summary_table(results))


def load_results(path: Path) -> list[Result]:
    """The results a run wrote to its results.json."""
    results = []
    for row in json.loads(path.read_text()):
        scores = {k: Score(**row[k]) if row[k] else None for k in ("project", "gmapping")}
        results.append(Result(row["case"], row["seed"], row["scans"], **scores))
    return results


def run() -> str:
    """The make-bench run: every case at BENCH_SEEDS (DAVINCI_SUITE_SEEDS, a comma list,
    overrides), GMapping run afresh so that the ratios are of one run; also updates the summary
    table in docs/slam.md."""
    seeds = [int(s) for s in os.environ.get("DAVINCI_SUITE_SEEDS", "").split(",") if s]
    results = run_suite(list(CASES), seeds or list(BENCH_SEEDS), Settings(gmapping="fresh"))
    update_slam_doc(summary_table(results))
    return bench_section(results)


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m davinci.bench.suite",
        description="Run the SLAM suite: davinci map and the GMapping baseline on every case and "
        "seed, scored against ground truth (ATE, relations, wall / CPU time, peak memory).",
    )
    parser.add_argument(
        "--cases", default=",".join(CASES), help=f"comma list of {', '.join(CASES)}"
    )
    parser.add_argument("--seeds", default="0,1,2", help="comma list of seeds (default 0,1,2)")
    parser.add_argument("--particles", type=int, default=PARTICLES)
    parser.add_argument("--resolution", type=float, default=RESOLUTION, help="m/cell")
    parser.add_argument("--scans", type=int, help="only the first SCANS scans of each case")
    gm = parser.add_mutually_exclusive_group()
    gm.add_argument(
        "--no-gmapping", action="store_true", help="never run GMapping; use cached results only"
    )
    gm.add_argument(
        "--fresh-gmapping",
        action="store_true",
        help="run GMapping even when cached (time ratios measured in this run)",
    )
    parser.add_argument(
        "--exact-odometry",
        action="store_true",
        help="odometry that is the ground truth itself (no faults, no noise): how close either "
        "system comes to a case's truth from a perfect prior",
    )
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="maps, PNGs, results.json")
    parser.add_argument("--cache", type=Path, default=DEFAULT_CACHE, help="logs, GMapping results")
    parser.add_argument(
        "--map-args",
        default="",
        help="further davinci map options, e.g. --map-args='--beam-skip 1' (with =)",
    )
    parser.add_argument(
        "--docs",
        action="store_true",
        help="write the tables into docs/benchmarks.md (the suite's section) and docs/slam.md",
    )
    parser.add_argument(
        "--from-results",
        type=Path,
        metavar="RESULTS_JSON",
        help="run nothing: print (and with --docs write) the tables of an earlier run",
    )
    return parser.parse_args(argv)


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    settings = Settings(
        particles=args.particles,
        resolution=args.resolution,
        cache=args.cache,
        out=args.out,
        gmapping="off" if args.no_gmapping else "fresh" if args.fresh_gmapping else "cached",
        scans=args.scans,
        extra=tuple(args.map_args.split()),
        exact_odometry=args.exact_odometry,
    )
    seeds = [int(seed) for seed in args.seeds.split(",")]
    if args.from_results:
        results = load_results(args.from_results)
    else:
        results = run_suite(args.cases.split(","), seeds, settings)
    if args.docs:
        write_docs(results)
    print(f"\n{summary_table(results)}\n\n{runs_table(results)}\n\n{_cost(results)}")
    print(f"maps: {settings.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
