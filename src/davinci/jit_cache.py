"""numba's on-disk cache of DAvinCi's kernels, fresh for the package's kernel sources as a whole.

numba checks a cached kernel against a hash of the one file that defines it. DAvinCi's kernels
inline and call kernels of other files (the scan matcher the likelihood field's, registration the
ray caster's), so a change to ``likelihood_field.py`` alone left the scan matcher's cached kernels
running the old rule: a test kept passing on the former free-cell step until the cache files were
deleted by hand. These locators stamp every kernel of the package with one hash of all its files
that use numba, so any change to any of them recompiles them all.

numba takes them from ``NUMBA_CACHE_LOCATOR_CLASSES``, which importing ``davinci`` sets (unless
the user chose locators), and imports this module only when it caches a kernel; functions outside
the package fall through to numba's own locators.
"""

from __future__ import annotations

import functools
import hashlib
from collections.abc import Callable
from pathlib import Path

from numba.core.caching import InTreeCacheLocator, UserWideCacheLocator

PACKAGE = Path(__file__).resolve().parent


@functools.cache
def kernel_sources_stamp() -> bytes:
    """One hash of every file of the package that uses numba (names and contents)."""
    digest = hashlib.sha256()
    for source in sorted(PACKAGE.rglob("*.py")):
        text = source.read_bytes()
        if b"numba" in text:
            digest.update(source.relative_to(PACKAGE).as_posix().encode())
            digest.update(text)
    return digest.digest()


def _in_package(py_file: str) -> bool:
    return Path(py_file).resolve().is_relative_to(PACKAGE)


class _PackageStamp:
    """For the package's functions only: numba's locator, stamped with kernel_sources_stamp."""

    def get_source_stamp(self) -> bytes:
        return kernel_sources_stamp()

    @classmethod
    def from_function(cls, py_func: Callable, py_file: str) -> object | None:
        return super().from_function(py_func, py_file) if _in_package(py_file) else None


class PackageInTreeLocator(_PackageStamp, InTreeCacheLocator):
    """The kernels' ``__pycache__`` next to their sources."""


class PackageUserWideLocator(_PackageStamp, UserWideCacheLocator):
    """The user-wide cache, where the sources' folder is not writable (a read-only install)."""
