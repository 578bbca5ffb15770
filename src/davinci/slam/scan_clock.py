"""Seconds per scan at the start and at the end of a run, kept in bounded memory.

A run whose cost grows with its length (a copy of every particle's whole path at each
resampling, a search over ever more cells) shows it as an end figure larger than the start
figure; the two are means over a window of scans, so that a 20 000-scan run stores no more than
a 200-scan one. Wall time says how long people wait, CPU time (this process, all its threads)
what the run costs on a shared machine.
"""

from __future__ import annotations

import time
from collections import deque

SCAN_TIME_WINDOW = 100
"""Scans averaged at each end of a run."""


class ScanClock:
    """Times consecutive scans; the first one (it lays the grid, and may compile) is left out."""

    def __init__(self, window: int = SCAN_TIME_WINDOW) -> None:
        if window < 1:
            raise ValueError(f"window must be >= 1 scan, got {window}")
        self.window = window
        self._first: list[tuple[float, float]] = []
        self._last: deque[tuple[float, float]] = deque(maxlen=window)
        self._scans = 0
        self._mark = (time.perf_counter(), time.process_time())

    def tick(self) -> None:
        """Call after each scan: the time since the previous tick is that scan's."""
        now = (time.perf_counter(), time.process_time())
        spent = (now[0] - self._mark[0], now[1] - self._mark[1])
        self._mark = now
        self._scans += 1
        if self._scans == 1:
            return
        if len(self._first) < self.window:
            self._first.append(spent)
        self._last.append(spent)

    def summary(self) -> dict[str, dict[str, float] | int]:
        """``{"start": {"wall", "cpu"}, "end": {"wall", "cpu"}, "window": scans}`` in seconds
        per scan (zeros before the second scan)."""
        return {
            "start": _means(self._first),
            "end": _means(list(self._last)),
            "window": len(self._last),
        }


def _means(spans: list[tuple[float, float]]) -> dict[str, float]:
    count = max(len(spans), 1)
    return {
        "wall": sum(wall for wall, _ in spans) / count,
        "cpu": sum(cpu for _, cpu in spans) / count,
    }
