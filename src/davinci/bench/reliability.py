"""The long fault and load runs of test/reliability (``DAVINCI_LONG=1``), their figures written
to docs/reliability.md: fuzzing every endpoint (>= 5000 requests), and clients mixing uploads,
map reads and builds while the gateway, the server, a recorder, the NameNode and the DataNode
are killed with SIGKILL."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
DOC = ROOT / "docs" / "reliability.md"
TESTS = ["test/reliability/test_fuzz.py", "test/reliability/test_faults.py"]


def measure(tests: list[str] = TESTS) -> tuple[dict, int]:
    """The figures of one long run of ``tests``, and pytest's exit status."""
    with tempfile.TemporaryDirectory(prefix="davinci-reliability-") as tmp:
        figures_file = Path(tmp) / "figures.jsonl"
        env = dict(os.environ, DAVINCI_LONG="1", DAVINCI_FIGURES=str(figures_file))
        status = subprocess.run(
            [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *tests],
            cwd=ROOT,
            env=env,
        ).returncode
        figures: dict = {}
        if figures_file.exists():
            for line in figures_file.read_text().splitlines():
                figures.update(json.loads(line))
    return figures, status


def section(figures: dict, status: int) -> str:
    fuzz, faults = figures.get("fuzz", {}), figures.get("faults", {})
    lines = [
        "## Reliability (long run)",
        "",
        f"pytest exit status {status} (0: every assertion held). Details: docs/reliability.md.",
        "",
        f"- fuzz: {fuzz.get('requests', '-')} requests, statuses {fuzz.get('statuses', '-')}",
        f"- faults: {faults.get('clients', '-')} clients for {faults.get('duration_s', '-')} s, "
        f"kills {faults.get('kills', '-')}, {faults.get('uploads_acknowledged', '-')} uploads "
        f"acknowledged, map reads p50 {faults.get('map_read_p50_ms', 0):.0f} ms / p99 "
        f"{faults.get('map_read_p99_ms', 0):.0f} ms",
    ]
    return "\n".join(lines)


def run() -> str:
    figures, status = measure()
    text = section(figures, status)
    DOC.write_text(update_measured(DOC.read_text(), figures, status))
    return text


def update_measured(document: str, figures: dict, status: int) -> str:
    """docs/reliability.md with its "Last long run" block replaced by these figures."""
    marker = "<!-- long run: written by make bench -->"
    head = document.split(marker)[0].rstrip()
    block = json.dumps({"pytest_status": status, **figures}, indent=1, sort_keys=True)
    return f"{head}\n\n{marker}\n\n```json\n{block}\n```\n"
