"""Global localization: latency, and right / refused / wrong answers, on several sets of cases.

Each set is a map rendered with known poses from every scan of a log but the held-out ones
(one in ten), which are then localized with no hint (whole map, all headings), 180 beams each.
An answer counts as found within SCAN_TOLERANCE (0.10 m / 2 deg) of the scan's true pose, and
wrong outside it; issue 12 asks for at least 95 % found, the rest refused rather than wrong, and a
median latency of at most 0.2 s on the Intel map. The sets:

- Intel, held out at three phases of the log (index 2, 5 and 8 mod 10): the true pose is
  intel-reference.txt's, GMapping's estimate; where the scan's neighbours in time fit it outside
  the tolerance of that (see ``neighbour_fit``), the reference is "disputed" and an answer within
  the tolerance of either estimate counts as found.
- Freiburg 079 (corrected log, another building): its poses the same way; every other beam.
- Three simulated worlds (davinci.sim): the true poses are exact.
- Freiburg 079 scans on the Intel map: every one must be refused.

Latency is wall time and this thread's CPU time per query: the machine is shared, and CPU time
is what a quiet machine's wall time would be.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw
from tqdm import tqdm

from davinci.io import ScanStream, open_scan_stream
from davinci.io.trajectory import read_trajectory
from davinci.maps import OccupancyMap
from davinci.maps.render import map_image
from davinci.registration import SCAN_TOLERANCE, SCAN_TUNING, GlobalMatcher, Match, scan_points
from davinci.sim.simulate import simulate
from davinci.slam.config import SlamConfig
from davinci.slam.grid import LOG_ODDS_SCALE
from davinci.slam.known_poses import map_with_known_poses

DATASETS = Path(__file__).resolve().parents[4] / "shared" / "datasets"
INTEL_LOG = DATASETS / "intel" / "intel-raw.clf"
INTEL_REFERENCE = DATASETS / "intel" / "intel-reference.txt"
FR079_LOG = DATASETS / "fr079" / "freiburg-079-corrected.log.gz"
HELD_OUT_EVERY, HELD_OUT_AT = 10, 5
INTEL_PHASES = (2, 5, 8)
FR079_QUERIES_EVERY = 4
"""Of Freiburg 079's 479 held-out scans, every fourth (120) is localized."""
SIM_WORLDS = ("office", "corridor-loop", "warehouse")
SIM_SEED = 1
NEIGHBOUR_SECONDS, MAX_NEIGHBOURS = 20.0, 200
"""Scans this close in time (at most this many, the nearest) make the map that checks a
reference pose: the robot's own view of the place, mapped without the scan."""
NEIGHBOUR_WINDOW = (0.3, 0.2)
"""Metres, radians around the reference pose where the neighbours' map is searched."""
HINT_OFFSET, HINT_WINDOW = np.array([0.2, -0.2, 0.1]), (0.5, 0.3)
FOREIGN_SCANS = 12
FIGURES = Path(__file__).resolve().parents[3] / "docs" / "figures"
FIGURE_REACH, FIGURE_SCALE = 5.0, 3
"""Metres around the scan and pixels per cell of the pictures of uncertain matches."""


def map_of(stream: ScanStream, poses: np.ndarray, resolution: float = 0.05) -> OccupancyMap:
    """The occupancy grid of ``stream``'s scans laid at ``poses`` (N, 3)."""
    log_odds, geometry = map_with_known_poses([(stream, poses)], SlamConfig(resolution=resolution))
    return OccupancyMap.from_log_odds(
        log_odds / LOG_ODDS_SCALE, resolution, (geometry.origin_x, geometry.origin_y, 0.0)
    )


def held_out_reference_map(
    stream: ScanStream, reference: np.ndarray, resolution: float = 0.05, phase: int = HELD_OUT_AT
) -> tuple[OccupancyMap, np.ndarray]:
    """(the map of every scan but the held-out ones (index ``phase`` mod 10) at its reference
    pose (N, 3), the held-out scans' indices)."""
    held_out = np.arange(len(stream)) % HELD_OUT_EVERY == phase
    kept = ScanStream(
        stream.source,
        stream.max_range,
        stream.laser_offset,
        [scan for scan, out in zip(stream, held_out, strict=True) if not out],
        stream.robot,
    )
    return map_of(kept, reference[~held_out], resolution), np.flatnonzero(held_out)


def pose_error(found: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    """(metres, radians) between two poses."""
    turn = (found[2] - truth[2] + math.pi) % (2 * math.pi) - math.pi
    return math.hypot(*(found[:2] - truth[:2])), abs(turn)


def within_tolerance(found: np.ndarray, truth: np.ndarray) -> bool:
    distance, turn = pose_error(found, truth)
    return distance <= SCAN_TOLERANCE[0] and turn <= SCAN_TOLERANCE[1]


def neighbour_fit(stream: ScanStream, reference: np.ndarray, index: int) -> np.ndarray | None:
    """Where scan ``index`` fits the map of the scans within NEIGHBOUR_SECONDS of it at their
    reference poses, searched near its own reference pose; None if it fits there with no
    confidence.

    A reference trajectory is an estimate: a pose can be off where its neighbours' are not
    (GMapping's particles take a turn on the spot wrongly), and a map of several visits can hold
    a place twice, a little apart. The scans next to it in time overlap it most and are mapped
    independently of it."""
    stamps = np.array([scan.stamp for scan in stream])
    gaps = np.abs(stamps - stamps[index])
    near = [int(j) for j in np.argsort(gaps, kind="stable")[1 : MAX_NEIGHBOURS + 1]]
    near = sorted(j for j in near if gaps[j] <= NEIGHBOUR_SECONDS)
    neighbours = ScanStream(
        stream.source, stream.max_range, stream.laser_offset, [stream[j] for j in near]
    )
    matcher = GlobalMatcher(map_of(neighbours, reference[near]), **SCAN_TUNING)
    scan = stream[index]
    points = scan_points(scan.ranges, scan.angles, stream.max_range, stream.laser_offset)
    fit = matcher.locate(points, (reference[index], *NEIGHBOUR_WINDOW), min_score=0.5)
    return fit.pose if isinstance(fit, Match) else None


@dataclass
class Tally:
    """What a set of no-hint queries gave."""

    name: str
    map_cells: tuple[int, int] = (0, 0)
    walls: list[float] = field(default_factory=list)
    cpus: list[float] = field(default_factory=list)
    hinted: list[float] = field(default_factory=list)
    found: int = 0
    refused: int = 0
    flagged_right: int = 0
    """Refused for a covariance above the limits although the pose was right."""
    disputed: list[str] = field(default_factory=list)
    wrong: list[str] = field(default_factory=list)
    position_sd: list[float] = field(default_factory=list)
    heading_sd: list[float] = field(default_factory=list)
    uncertain: list[tuple[int, np.ndarray, Match]] = field(default_factory=list)
    """Refused for their covariance: (scan index, its points, the match refused)."""
    figures: list[Path] = field(default_factory=list)

    @property
    def total(self) -> int:
        return self.found + self.refused + len(self.wrong)


def localize_all(
    tally: Tally,
    matcher: GlobalMatcher,
    stream: ScanStream,
    queries: np.ndarray,
    truths: list[list[np.ndarray]],
    every_beam: int = 1,
) -> Tally:
    """Localize each query scan with no hint (and once with a hint, for its latency); found is
    within tolerance of any of its ``truths`` (the reference first)."""
    for k, index in enumerate(tqdm(queries, desc=tally.name, unit="scan", leave=False)):
        scan = stream[index]
        ranges, angles = scan.ranges[::every_beam], scan.angles[::every_beam]
        points = scan_points(ranges, angles, stream.max_range, stream.laser_offset)
        wall, cpu = time.perf_counter(), time.thread_time()
        answer = matcher.locate(points)
        tally.walls.append(time.perf_counter() - wall)
        tally.cpus.append(time.thread_time() - cpu)
        if isinstance(answer, Match):
            tally.position_sd.append(answer.position_sd()[0])
            tally.heading_sd.append(answer.heading_sd())
            if any(within_tolerance(answer.pose, truth) for truth in truths[k]):
                tally.found += 1
            else:
                errors = ", ".join(
                    f"{distance:.3f} m / {math.degrees(turn):.1f} deg"
                    for distance, turn in (pose_error(answer.pose, t) for t in truths[k])
                )
                tally.wrong.append(
                    f"scan {index}: {errors} from the reference"
                    f"{' / the neighbours fit' if len(truths[k]) > 1 else ''}, score "
                    f"{answer.score:.2f}, sd {answer.position_sd()[0]:.3f} m / "
                    f"{math.degrees(answer.heading_sd()):.2f} deg"
                )
        else:
            tally.refused += 1
            if answer.match is not None:
                tally.uncertain.append((int(index), points, answer.match))
            if answer.match is not None and any(
                within_tolerance(answer.match.pose, truth) for truth in truths[k]
            ):
                tally.flagged_right += 1
        wall = time.perf_counter()
        matcher.locate(points, (truths[k][0] + HINT_OFFSET, *HINT_WINDOW))
        tally.hinted.append(time.perf_counter() - wall)
    return tally


def intel_tallies() -> list[Tally]:
    stream = open_scan_stream(INTEL_LOG)
    reference = read_trajectory(INTEL_REFERENCE)[:, 1:]
    return [
        reference_tally(f"Intel, held out at {phase} mod 10", "intel", stream, reference, phase)
        for phase in INTEL_PHASES
    ]


def reference_tally(
    name: str,
    slug: str,
    stream: ScanStream,
    reference: np.ndarray,
    phase: int,
    every: int = 1,
    every_beam: int = 1,
) -> Tally:
    """A set of held-out real scans, each judged against its reference pose unless its
    neighbours fit it elsewhere (``neighbour_fit``)."""
    occupancy, queries = held_out_reference_map(stream, reference, phase=phase)
    queries = queries[::every]
    matcher = GlobalMatcher(occupancy, **SCAN_TUNING)
    tally = Tally(name, (occupancy.width, occupancy.height))
    truths = []
    for index in tqdm(queries, desc=f"{name}: neighbours", unit="scan", leave=False):
        truths.append([reference[index]])
        fit = neighbour_fit(stream, reference, index)
        if fit is not None and not within_tolerance(fit, reference[index]):
            distance, turn = pose_error(fit, reference[index])
            tally.disputed.append(f"{index} ({distance:.3f} m, {math.degrees(turn):.1f} deg)")
            truths[-1].append(fit)
    localize_all(tally, matcher, stream, queries, truths, every_beam)
    FIGURES.mkdir(parents=True, exist_ok=True)
    for index, points, match in tally.uncertain:
        path = FIGURES / f"localize-uncertain-{slug}-{index}.png"
        tally.figures.append(render_uncertain(path, occupancy, points, reference[index], match))
    return tally


def fr079_tally() -> Tally:
    stream = open_scan_stream(FR079_LOG)
    poses = np.array([scan.odom_pose for scan in stream])  # the corrected log's poses
    return reference_tally(
        "Freiburg 079, every other beam",
        "fr079",
        stream,
        poses,
        HELD_OUT_AT,
        FR079_QUERIES_EVERY,
        2,
    )


def simulated_tally(world: str) -> Tally:
    run = simulate(world, SIM_SEED)
    truth = run.truth[:, 1:]
    occupancy, queries = held_out_reference_map(run.stream, truth)
    matcher = GlobalMatcher(occupancy, **SCAN_TUNING)
    tally = Tally(f"simulated {world} (seed {SIM_SEED})", (occupancy.width, occupancy.height))
    return localize_all(tally, matcher, run.stream, queries, [[truth[i]] for i in queries])


def render_uncertain(
    path: Path, occupancy: OccupancyMap, points: np.ndarray, truth: np.ndarray, match: Match
) -> Path:
    """A PNG of the map around a scan refused for its covariance: its points at the true pose
    (blue) and at the refused match (red), each pose a dot with a stroke along its heading."""
    image = map_image(occupancy).convert("RGB")
    reach = round(FIGURE_REACH / occupancy.resolution)
    column, row = occupancy.world_to_grid(truth[None, :2])[0]
    top = occupancy.height - row
    image = image.crop((column - reach, top - reach, column + reach, top + reach))
    image = image.resize((2 * reach * FIGURE_SCALE,) * 2, Image.NEAREST)
    draw = ImageDraw.Draw(image)

    def pixels(xy: np.ndarray) -> np.ndarray:
        grid = occupancy.world_to_grid(xy)
        return (
            np.column_stack(
                (grid[:, 0] - column + reach, occupancy.height - grid[:, 1] - top + reach)
            )
            * FIGURE_SCALE
        )

    for pose, colour in ((truth, (30, 90, 220)), (match.pose, (220, 30, 30))):
        cos, sin = math.cos(pose[2]), math.sin(pose[2])
        world = pose[:2] + points @ np.array([[cos, sin], [-sin, cos]])
        for u, v in pixels(world):
            draw.rectangle((u - 1, v - 1, u + 1, v + 1), fill=colour)
        ends = pixels(np.array([pose[:2], pose[:2] + 0.5 * np.array([cos, sin])]))
        draw.line([tuple(end) for end in ends], fill=colour, width=2)
        u, v = ends[0]
        draw.ellipse((u - 4, v - 4, u + 4, v + 4), fill=colour)
    image.save(path, format="PNG")
    return path


def foreign_refusals(matcher: GlobalMatcher) -> tuple[int, int, list[float]]:
    """(refused, asked, wall times) for Freiburg 079 scans localized on the Intel map."""
    freiburg = open_scan_stream(FR079_LOG)
    refused, walls = 0, []
    for scan in freiburg[:: len(freiburg) // FOREIGN_SCANS]:
        points = scan_points(scan.ranges, scan.angles, freiburg.max_range, freiburg.laser_offset)
        began = time.perf_counter()
        refused += not isinstance(matcher.locate(points), Match)
        walls.append(time.perf_counter() - began)
    return refused, len(walls), walls


def _percentiles(values: list[float]) -> str:
    p50, p99 = np.percentile(values, [50, 99])
    return f"{p50:.3f} / {p99:.3f} / {max(values):.3f}"


def _row(tally: Tally) -> str:
    percent = 100 * tally.found / tally.total
    return (
        f"| {tally.name} | {tally.map_cells[0]} x {tally.map_cells[1]} | {tally.total} | "
        f"{tally.found} ({percent:.1f} %) | {tally.refused} ({tally.flagged_right} right) | "
        f"{len(tally.wrong)} | {len(tally.disputed)} | {_percentiles(tally.walls)} | "
        f"{_percentiles(tally.cpus)} | {np.median(tally.hinted):.3f} | "
        f"{max(tally.position_sd):.3f} / {math.degrees(max(tally.heading_sd)):.2f} |"
    )


def run() -> str:
    load_before = os.getloadavg()[0]
    intel_stream = open_scan_stream(INTEL_LOG)
    intel_reference = read_trajectory(INTEL_REFERENCE)[:, 1:]
    intel_map, _ = held_out_reference_map(intel_stream, intel_reference)
    began = time.perf_counter()
    intel_matcher = GlobalMatcher(intel_map, **SCAN_TUNING)
    build_s = time.perf_counter() - began
    scan = intel_stream[0]
    intel_matcher.locate(scan_points(scan.ranges, scan.angles, intel_stream.max_range))  # compiles
    tallies = [*intel_tallies(), fr079_tally(), *(simulated_tally(w) for w in SIM_WORLDS)]
    foreign_refused, foreign, foreign_walls = foreign_refusals(intel_matcher)
    load_after = os.getloadavg()[0]
    wrong = [f"{t.name}: {w}" for t in tallies for w in t.wrong] or ["none"]
    disputed = [f"{t.name}: {', '.join(t.disputed)}" for t in tallies if t.disputed] or ["none"]
    max_position_sd = SCAN_TUNING["max_position_sd"]
    return "\n".join(
        [
            "## Localization (global scan-to-map matching)",
            "",
            "Each map is rendered at 0.05 m with known poses from every scan but one in ten; the "
            "held-out scans are localized with no hint (whole map, all headings), 180 beams. "
            f"Found: within {SCAN_TOLERANCE[0]} m / {math.degrees(SCAN_TOLERANCE[1]):.0f} deg of "
            "the true pose; refused: no pose returned (in brackets: refused for a covariance "
            "above the limits although the pose it carried was right); wrong: a pose returned "
            "outside the tolerance. A match is refused unless its 95 % region lies within the "
            f"tolerance: position sd at most {max_position_sd:.3f} m, heading sd at most "
            f"{math.degrees(SCAN_TUNING['max_heading_sd']):.2f} deg. Real logs' true poses are "
            "the reference's; where the scan fits the map of the scans within "
            f"{NEIGHBOUR_SECONDS:g} s of it (searched within {NEIGHBOUR_WINDOW[0]} m / "
            f"{NEIGHBOUR_WINDOW[1]} rad of the reference) outside the tolerance, the reference is "
            "disputed and an answer within the tolerance of either counts as found. Intel matcher "
            f"built in {build_s:.2f} s. Load average {load_before:.1f} -> {load_after:.1f} on "
            f"{os.cpu_count()} cores (shared): CPU time is the quiet-machine figure.",
            "",
            "| set | map cells | scans | found | refused | wrong | reference disputed | "
            "no hint, wall s (median / p99 / max) | no hint, CPU s | hint 0.5 m / 0.3 rad, "
            "median wall s | largest accepted sd, m / deg |",
            "|---|---|---|---|---|---|---|---|---|---|---|",
            *(_row(tally) for tally in tallies),
            "",
            f"Wrong answers: {'; '.join(wrong)}.",
            "",
            f"References disputed by the neighbours: {'; '.join(disputed)}.",
            "",
            f"Freiburg 079 scans on the Intel map refused: {foreign_refused} of {foreign} "
            f"(wall s {_percentiles(foreign_walls)}).",
            "",
            "Scans refused for their covariance, drawn on the map at their true pose (blue) and "
            "at the refused match (red): "
            + (
                ", ".join(f"docs/figures/{path.name}" for t in tallies for path in t.figures)
                or "none"
            )
            + ".",
        ]
    )
