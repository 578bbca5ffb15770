"""The ``davinci`` command line: one module per subcommand, each with ``register(subparsers)``."""

from __future__ import annotations

import argparse
import importlib
import sys

from davinci.io.errors import DataError

# Subcommand modules (davinci.cli.<name>); each defines register(subparsers) and sets `func`.
COMMANDS = [
    "import_cmd",
    "info_cmd",
    "map_cmd",
    "plan_cmd",
    "eval_cmd",
    "simulate_cmd",
    "token_cmd",
    "hadoop_cmd",
    "emulate_cmd",
    "demo_cmd",
]


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser of every subcommand, or of ``command`` alone if it names one: a run then
    imports only its own subcommand's module (the others pull in planning's scipy.ndimage,
    Hadoop, the gateway: a second of start-up for a ``davinci map``)."""
    parser = argparse.ArgumentParser(
        prog="davinci",
        description="DAvinCi: robot data, FastSLAM map building and map serving.",
    )
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    named = f"{command}_cmd"
    for name in [named] if named in COMMANDS else COMMANDS:
        importlib.import_module(f"davinci.cli.{name}").register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args = build_parser(argv[0] if argv else None).parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except DataError as error:
        print(f"davinci {args.command}: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
