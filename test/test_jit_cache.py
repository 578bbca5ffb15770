"""numba's cache of the package's kernels is stamped with all their sources (davinci.jit_cache)."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest
from numba.core.caching import InTreeCacheLocator

import davinci.jit_cache as jit_cache
from davinci.slam import likelihood_field, scan_matcher


def test_the_packages_kernels_are_stamped_with_all_their_sources() -> None:
    for kernel in (likelihood_field.likelihood_field_score, scan_matcher.match_particles):
        locator = kernel._cache._impl._locator
        assert isinstance(locator, jit_cache.PackageInTreeLocator)
        assert locator.get_source_stamp() == jit_cache.kernel_sources_stamp()


def test_editing_a_callees_file_changes_every_kernels_stamp(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "caller.py").write_text("from numba import njit\nfrom callee import f\n")
    (tmp_path / "callee.py").write_text("from numba import njit\nSTEP = 1.4\n")
    (tmp_path / "docs.py").write_text("TEXT = 'no kernels here'\n")
    monkeypatch.setattr(jit_cache, "PACKAGE", tmp_path)
    jit_cache.kernel_sources_stamp.cache_clear()
    try:
        before = jit_cache.kernel_sources_stamp()
        (tmp_path / "docs.py").write_text("TEXT = 'still none'\n")
        jit_cache.kernel_sources_stamp.cache_clear()
        assert jit_cache.kernel_sources_stamp() == before
        (tmp_path / "callee.py").write_text("from numba import njit\nSTEP = 2.5\n")
        jit_cache.kernel_sources_stamp.cache_clear()
        assert jit_cache.kernel_sources_stamp() != before
    finally:
        jit_cache.kernel_sources_stamp.cache_clear()


def test_functions_outside_the_package_keep_numbas_own_locator(tmp_path: Path) -> None:
    source = tmp_path / "theirs.py"
    source.write_text(
        "from numba import njit\n\n@njit(cache=True)\ndef twice(x):\n    return 2 * x\n"
    )
    spec = importlib.util.spec_from_file_location("theirs", source)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    locator = module.twice._cache._impl._locator
    assert type(locator) is InTreeCacheLocator
    assert module.twice(21) == 42


def test_a_process_that_imports_numba_before_davinci_still_uses_the_package_stamps() -> None:
    probe = (
        "import numba, davinci.slam.likelihood_field as f; "
        "print(type(f.likelihood_field_score._cache._impl._locator).__name__)"
    )
    # Not inherited from this process, where importing davinci set it.
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_LOCATOR_CLASSES"}
    shown = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, check=True, env=env
    )
    assert shown.stdout.strip() == "PackageInTreeLocator"
