"""The map tasks' packed environment is complete: unpacked anywhere, the system python3 with no
site-packages of its own imports everything a map or reduce task imports from it alone."""

from __future__ import annotations

import subprocess
import tarfile
from pathlib import Path

from testpaths import ROOT

from davinci.hadoop.pyenv import TASK_MODULES, packed_environment


def test_the_packed_environment_alone_imports_the_task_modules(tmp_path: Path) -> None:
    archive = packed_environment(tmp_path / "cache")
    assert packed_environment(tmp_path / "cache") == archive  # unchanged: not packed again
    unpacked = tmp_path / "container" / "pyenv"
    with tarfile.open(archive) as tar:
        tar.extractall(unpacked)  # our own archive (Python 3.11.2 has no extraction filters)
    probe = (
        "import importlib, sys\n"
        "for name in sys.argv[1:]:\n"
        "    importlib.import_module(name)\n"
        "import davinci; print(davinci.__file__)\n"
    )
    done = subprocess.run(
        ["/usr/bin/python3", "-S", "-c", probe, *TASK_MODULES, "davinci.team.mapreduce"],
        env={"PATH": "/usr/bin:/bin", "PYTHONPATH": f"{unpacked}:{unpacked}/site-packages"},
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert Path(done.stdout.strip()).is_relative_to(unpacked)
    assert not Path(done.stdout.strip()).resolve().is_relative_to(ROOT)
