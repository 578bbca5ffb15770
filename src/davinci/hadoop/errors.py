"""Errors of the Hadoop integration, each naming what is wrong and where to look."""

from __future__ import annotations


class HadoopError(RuntimeError):
    """A cluster or job operation failed; the message says which and points at the logs."""
