"""The README's command block, run verbatim as a newcomer would: in a fresh directory beside the
datasets, with its own home (so `davinci hadoop` formats and starts a cluster of its own)."""

from __future__ import annotations

import os
import re
import socket
import subprocess
from contextlib import ExitStack
from pathlib import Path

import pytest
from testpaths import DATASETS, ROOT

from davinci.hadoop.cluster import PORT_NAMES


def readme_block(heading: str) -> str:
    """The first ```bash block after ``heading`` in README.md, as written."""
    text = (ROOT / "README.md").read_text()
    section = text.split(f"\n{heading}\n", 1)[1]
    return re.search(r"```bash\n(.*?)```", section, re.S).group(1)


def free_port_base() -> int:
    """A base whose len(PORT_NAMES) consecutive loopback ports are free now."""
    for _ in range(200):
        with socket.socket() as probe:
            probe.bind(("127.0.0.1", 0))
            base = probe.getsockname()[1]
        if base + len(PORT_NAMES) > 65535:
            continue
        with ExitStack() as stack:
            try:
                for port in range(base, base + len(PORT_NAMES)):
                    stack.enter_context(socket.socket()).bind(("127.0.0.1", port))
            except OSError:
                continue
        return base
    raise RuntimeError("no free run of loopback ports")


@pytest.fixture
def newcomer(tmp_path: Path) -> dict:
    """A checkout-like directory with ../shared beside it, and a home of its own."""
    work, home = tmp_path / "davinci", tmp_path / "home"
    work.mkdir()
    home.mkdir()
    (tmp_path / "shared").symlink_to(DATASETS.parent)
    env = dict(os.environ, HOME=str(home), DAVINCI_HADOOP_PORT_BASE=str(free_port_base()))
    env.pop("DAVINCI_HADOOP_STATE", None)
    env.pop("HADOOP_CONF_DIR", None)
    return {"work": work, "home": home, "env": env}


def test_the_readme_command_block_runs_verbatim(newcomer: dict) -> None:
    block = readme_block("## The command line")
    assert "|" not in block.replace("\\\n", "")  # one command a line, none to choose from
    script = f"set -euo pipefail\nsource {ROOT}/env.sh\ncd {newcomer['work']}\n{block}"
    try:
        run = subprocess.run(
            ["bash", "-c", script],
            env=newcomer["env"],
            capture_output=True,
            text=True,
            timeout=1800,
        )
    finally:  # a block that failed half-way must not leave its cluster running
        subprocess.run(
            ["bash", "-c", f"source {ROOT}/env.sh && davinci hadoop stop"],
            env=newcomer["env"],
            capture_output=True,
        )
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    work = newcomer["work"]
    for made in ("intel.bag", "run.bag", "out/intel/map.yaml", "out/intel-yarn/map.yaml"):
        assert (work / made).is_file(), made
    assert "scans: 910 in " in run.stdout and "on the hadoop backend" in run.stdout
    assert re.search(r"YARN application_\d+_\d+: http://127\.0\.0\.1:\d+/proxy/", run.stderr)
    assert (newcomer["home"] / ".davinci" / "hadoop" / "cluster.json").is_file()
    # Every file the block wrote in the "repository root" is git-ignored there.
    written = [str(p.relative_to(work)) for p in work.rglob("*") if p.is_file()]
    ignored = subprocess.run(
        ["git", "check-ignore", "--no-index", "--stdin"],
        cwd=ROOT,
        input="\n".join(written),
        capture_output=True,
        text=True,
    ).stdout.split()
    assert sorted(set(written) - set(ignored)) == []
