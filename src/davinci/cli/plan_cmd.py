"""``davinci plan MAP.yaml --start X,Y --goal X,Y -o plan.png``: a global plan on a map_server map,
drawn on the map (and printed as JSON with --json)."""

from __future__ import annotations

import argparse
import json
import sys

from davinci.maps import read_map_server, render_png
from davinci.planning import PlanningError, inflate, make_plan
from davinci.planning.costmap import DEFAULT_INFLATION_MARGIN


def point(text: str) -> tuple[float, float]:
    try:
        x, y = (float(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y in metres, got {text!r}") from None
    return x, y


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "plan",
        help="plan a collision-free path on a map and draw it",
        description="Inflate the map's obstacles by the robot's radius (as costmap_2d does), "
        "search the grid with A*, smooth the path and write it drawn on the map as a PNG.",
    )
    parser.add_argument("map", help="map_server YAML (map.yaml)")
    parser.add_argument("--start", type=point, required=True, metavar="X,Y")
    parser.add_argument("--goal", type=point, required=True, metavar="X,Y")
    parser.add_argument("-o", "--output", required=True, metavar="PNG")
    parser.add_argument("--radius", type=float, default=0.2, help="robot footprint radius, m")
    parser.add_argument(
        "--inflation", type=float, default=DEFAULT_INFLATION_MARGIN, help="decaying cost, m"
    )
    parser.add_argument("--tolerance", type=float, default=0.0, help="goal relaxation, m")
    parser.add_argument("--allow-unknown", action="store_true", help="plan through unknown")
    parser.add_argument("--scale", type=int, default=2, help="pixels per map cell")
    parser.add_argument("--json", action="store_true", help="print the plan as JSON")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    occ_map = read_map_server(args.map)
    try:
        costmap = inflate(occ_map, args.radius, inflation_radius=args.radius + args.inflation)
        plan = make_plan(
            costmap,
            args.start,
            args.goal,
            tolerance=args.tolerance,
            allow_unknown=args.allow_unknown,
        )
    except PlanningError as error:
        print(f"davinci plan: no plan ({error.reason}): {error}", file=sys.stderr)
        return 1
    except ValueError as error:
        print(f"davinci plan: {error}", file=sys.stderr)
        return 2
    render_png(args.output, occ_map, [plan.points], scale=args.scale)
    summary = {
        "length_m": plan.length,
        "goal": list(plan.goal),
        "seconds": plan.seconds,
        "expanded": plan.expanded,
        "image": args.output,
    }
    if args.json:
        print(json.dumps({**summary, "path": plan.points.tolist()}))
    else:
        print(
            f"plan of {plan.length:.2f} m ({len(plan.points)} poses) in "
            f"{1000 * plan.seconds:.1f} ms; drawn in {args.output}"
        )
    return 0
