"""``python -m davinci.bench [MODULE ...]``: run benchmark modules and write docs/benchmarks.md.

With module names, only those run: their sections of the document are replaced (or added) and
every other module's section is kept as it was, so one area can re-measure without the others.
"""

from __future__ import annotations

import importlib
import platform
import sys
from pathlib import Path

BENCHMARKS = [
    "davinci.bench.slam",
    "davinci.bench.scan_matching",
    "davinci.bench.http",
    "davinci.bench.hadoop",
    "davinci.bench.localization",
    "davinci.bench.planning",
    "davinci.bench.team",
    "davinci.bench.reliability",
    "davinci.bench.large_log",
    "davinci.bench.suite",
    "davinci.bench.revisits",
]
"""Modules with ``run() -> str`` (a markdown section starting ``## Title``); other areas add theirs
here."""

DOC = Path(__file__).resolve().parents[3] / "docs" / "benchmarks.md"


def split_sections(text: str) -> dict[str, str]:
    """The ``## `` sections of a markdown document by title line, in order (the header dropped)."""
    sections: dict[str, str] = {}
    title = None
    for line in text.splitlines(keepends=True):
        if line.startswith("## "):
            title = line.strip()
            sections[title] = ""
        if title is not None:
            sections[title] += line
    return {title: body.strip() for title, body in sections.items()}


def main(argv: list[str] | None = None) -> int:
    names = argv if argv else BENCHMARKS
    sections = split_sections(DOC.read_text()) if argv and DOC.exists() else {}
    for name in names:
        print(f"== {name}", flush=True)
        section = importlib.import_module(name).run().strip()
        sections[section.splitlines()[0].strip()] = section
    header = (
        "# Benchmarks\n\nWritten by `make bench` (`python -m davinci.bench`) on "
        f"{platform.node()}: {platform.processor() or platform.machine()}, "
        f"Python {platform.python_version()}."
    )
    DOC.parent.mkdir(exist_ok=True)
    DOC.write_text("\n\n".join([header, *sections.values()]) + "\n")
    print(f"wrote {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
