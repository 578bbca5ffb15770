"""The map tasks' Python environment, packed once and shipped through YARN's distributed cache.

A node of the cluster needs a JDK, Hadoop and a ``python3`` of the same version as the client,
nothing of the project: each job names an archive in HDFS (``mapreduce.job.cache.archives``,
pydoop's ``--cache-archive``) that YARN localizes once per NodeManager and unpacks in every
task's working directory as ``pyenv/``::

    pyenv/davinci/        the davinci package, from this checkout's sources
    pyenv/site-packages/  every installed distribution a map task imports (numpy, numba, ...)

The task runs ``python3`` from the node's own PATH with ``PYTHONPATH=pyenv/...``. What to ship
is found by importing the task's modules in a fresh interpreter and keeping each top-level
package that was loaded from a site-packages or dist-packages folder (with its ``.libs``
folder of bundled shared libraries); tests and bytecode caches of those are left out.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
import tarfile
from importlib.metadata import packages_distributions
from pathlib import Path

import davinci

LINK_NAME = "pyenv"
TASK_PYTHON = "python3"
"""The interpreter a task runs: the node's own, found on the NodeManager's PATH."""
TASK_MODULES = (
    "davinci.hadoop.fastslam_job",
    "davinci.io.bag",
    "davinci.io.carmen",
    "davinci.registration",
    "davinci.team.continuation",
    "davinci.team.fusion",
)
"""What a map or reduce task imports, lazily imported modules included: the readers, and the team
tasks' registration, continuation and fusion (GTSAM, scipy.ndimage), which davinci.team.mapreduce
imports where they are used so that a single-robot run does not load them."""
SKIPPED_PARTS = {"__pycache__", "tests"}

_IMPORTED = """
import importlib, json, sys
for name in sys.argv[1:]:
    importlib.import_module(name)
files = {n: getattr(m, "__file__", None) for n, m in list(sys.modules.items())}
print(json.dumps({n: f for n, f in files.items() if f}))
"""


def installed_roots(modules: tuple[str, ...] = TASK_MODULES) -> list[Path]:
    """Files and folders under site-/dist-packages that importing ``modules`` loads from."""
    loaded = json.loads(
        subprocess.run(
            [sys.executable, "-c", _IMPORTED, *modules], capture_output=True, text=True, check=True
        ).stdout
    )
    distributions = packages_distributions()
    roots: set[Path] = set()
    for name, file in loaded.items():
        path = Path(file)
        top = name.split(".")[0]
        for parent in path.parents:
            if parent.name in ("site-packages", "dist-packages") and top != "davinci":
                first = path.relative_to(parent).parts[0]
                roots.add(parent / first)
                # auditwheel's bundled libraries, named after the distribution (PIL: pillow.libs)
                for dist in {top, *distributions.get(top, [])}:
                    roots.update(p for p in parent.glob("*.libs") if p.stem.lower() == dist.lower())
                break
    return sorted(roots)


def _members(roots: list[Path]) -> list[tuple[Path, str]]:
    """(file, name in the archive) for the davinci sources and every installed root."""
    package = Path(davinci.__path__[-1])  # the sources (a catkin devel space adds a shim first)
    members = [
        (file, f"davinci/{file.relative_to(package)}")
        for file in sorted(package.rglob("*"))
        if file.is_file() and not SKIPPED_PARTS & set(file.relative_to(package).parts)
    ]
    for root in roots:
        files = [root] if root.is_file() else sorted(p for p in root.rglob("*") if p.is_file())
        for file in files:
            inside = file.relative_to(root.parent)
            if not SKIPPED_PARTS & set(inside.parts[1:]):
                members.append((file, f"site-packages/{inside}"))
    return members


def fingerprint(members: list[tuple[Path, str]]) -> str:
    """Names, sizes and modification times of what would be packed: a changed source or a
    reinstalled package gives a new archive, an unchanged environment the one already built."""
    digest = hashlib.sha256(f"{sys.version_info[:2]}".encode())
    for file, name in members:
        stat = file.stat()
        digest.update(f"{name}\0{stat.st_size}\0{stat.st_mtime_ns}\n".encode())
    return digest.hexdigest()[:16]


def packed_environment(cache_dir: Path) -> Path:
    """The archive of this environment (built into ``cache_dir`` unless already there)."""
    members = _members(installed_roots())
    archive = cache_dir / f"pyenv-{fingerprint(members)}.tar.gz"
    if archive.is_file():
        return archive
    cache_dir.mkdir(parents=True, exist_ok=True)
    partial = archive.with_name(f".{archive.name}.{os.getpid()}.partial")  # packers side by side
    with tarfile.open(partial, "w:gz", compresslevel=1) as tar:
        for file, name in members:
            tar.add(file, arcname=name, recursive=False)
    partial.replace(archive)
    return archive


def task_pythonpath() -> str:
    """PYTHONPATH of a task, relative to its working directory (where the archive is unpacked)."""
    return f"${{PWD}}/{LINK_NAME}:${{PWD}}/{LINK_NAME}/site-packages"
