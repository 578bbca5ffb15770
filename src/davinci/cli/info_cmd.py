"""``davinci info FILE``: what a CARMEN log or bag holds, as a roboticist first wants to know."""

from __future__ import annotations

import argparse

import numpy as np

from davinci.io import ScanStream, open_scan_stream
from davinci.slam.raycast import beam_returns


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "info",
        help="summarise a CARMEN log or bag",
        description="Scans, duration, distance travelled, beams and range limits of a log or bag.",
    )
    parser.add_argument("file", help="CARMEN log (.clf/.log[.gz]) or ROS bag (.bag)")
    parser.add_argument("--robot", help="robot whose scans to read (bags with several robots)")
    parser.set_defaults(func=run)


def summarise(stream: ScanStream) -> dict[str, object]:
    """The figures `davinci info` prints, as a dictionary."""
    ranges = np.concatenate([scan.ranges for scan in stream])
    returns = ranges[beam_returns(ranges, stream.max_range)]
    beams = sorted({len(scan.ranges) for scan in stream})
    first = stream[0]
    return {
        "source": stream.source,
        "robot": stream.robot,
        "scans": len(stream),
        "duration_s": stream.duration(),
        "distance_m": stream.distance_travelled(),
        "beams": beams,
        "fov_deg": float(np.degrees(first.angles[-1] - first.angles[0])),
        "angle_min_deg": float(np.degrees(first.angles[0])),
        "max_range_m": stream.max_range,
        "range_min_m": float(returns.min()) if len(returns) else None,
        "range_max_m": float(returns.max()) if len(returns) else None,
        "no_return_fraction": float(1 - len(returns) / len(ranges)),
    }


def run(args: argparse.Namespace) -> int:
    info = summarise(open_scan_stream(args.file, robot=args.robot))
    beams = "/".join(str(n) for n in info["beams"])
    returns = (
        f"{info['range_min_m']:.2f} .. {info['range_max_m']:.2f} m"
        if info["range_min_m"] is not None
        else "none"
    )
    print(f"file:        {info['source']}")
    print(f"robot:       {info['robot']}")
    print(f"scans:       {info['scans']}")
    print(f"duration:    {info['duration_s']:.1f} s")
    print(f"distance:    {info['distance_m']:.1f} m (odometry)")
    print(
        f"beams:       {beams} over {info['fov_deg']:.1f} deg from {info['angle_min_deg']:.1f} deg"
    )
    print(f"max range:   {info['max_range_m']:g} m (readings at or beyond it: no return)")
    print(f"returns:     {returns}, no return in {100 * info['no_return_fraction']:.1f} % of beams")
    return 0
