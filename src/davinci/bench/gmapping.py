"""The GMapping baseline of ../shared/tools/gmapping-baseline: built from its source into a cache
and run on CARMEN logs, a yardstick only (nothing of it is part of the project).

Builds go into a folder named by the hash of the baseline's source, so a changed baseline is
rebuilt and results cached under that hash are never mixed with another build's.
"""

from __future__ import annotations

import hashlib
import subprocess
from pathlib import Path

BASELINE = Path(__file__).resolve().parents[4] / "shared" / "tools" / "gmapping-baseline"
"""The baseline's read-only source folder (build.sh, the runner, openslam_gmapping)."""
BUILD_SECONDS = 600
"""A build that takes longer than this is stuck (it takes about 30 s)."""


def source_hash(baseline: Path = BASELINE) -> str:
    """SHA-256 (first 16 hex digits) over the baseline's file names and contents."""
    digest = hashlib.sha256()
    for path in sorted(p for p in baseline.rglob("*") if p.is_file()):
        digest.update(str(path.relative_to(baseline)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def build(cache: Path, baseline: Path = BASELINE) -> Path:
    """The baseline's binary, built by its build.sh into ``cache/gmapping-<hash>`` if not there."""
    if not (baseline / "build.sh").is_file():
        raise FileNotFoundError(f"no GMapping baseline at {baseline} (build.sh missing)")
    folder = cache / f"gmapping-{source_hash(baseline)}"
    binary = folder / "gmapping_carmen"
    if not binary.is_file():
        folder.mkdir(parents=True, exist_ok=True)
        result = subprocess.run(
            ["bash", str(baseline / "build.sh"), str(folder)],
            capture_output=True,
            text=True,
            timeout=BUILD_SECONDS,
        )
        if result.returncode or not binary.is_file():
            raise RuntimeError(f"building the GMapping baseline failed:\n{result.stderr[-2000:]}")
    return binary


def gmapping_command(
    binary: Path, log: Path, out: Path, particles: int, resolution: float, seed: int
) -> list[str]:
    """The command line writing GMapping's ``t x y theta`` path for ``log`` into ``out``."""
    return [str(binary), str(log), str(out), str(particles), str(resolution), str(seed)]
