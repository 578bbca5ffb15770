"""Every particle's path, in memory that does not grow with particles x scans.

Resampling copies particles, so some scans later all of an island's particles descend from one
ancestor, and their paths agree on every pose before their lineages joined. The paths are kept
as one shared head (the poses all particles agree on) and K tails since then. When the tails
fill their buffer, the poses all of them agree on move to the head; the buffer doubles only if
that frees less than half of it. Memory is then the one path (24 bytes a scan, what the output
holds anyway) plus K tails as long as the lineages are deep, and resampling copies a tail, not a
whole path: a 20 000-scan run costs per scan what a 200-scan one does (GMapping keeps its
particles' paths as a tree of shared poses for the same reason).
"""

from __future__ import annotations

import numpy as np

TAIL_CAPACITY = 64
"""Poses per tail at first (doubled when the lineages are deeper than half of it)."""


class ParticlePaths:
    """The (x, y, theta) path of each of K particles, one pose per scan, appended together."""

    def __init__(self, paths: np.ndarray) -> None:
        """Start from ``paths`` (K, T, 3), the paths so far (T may be 0)."""
        paths = np.asarray(paths, dtype=np.float64)
        count, length, _ = paths.shape
        self._head = np.empty((max(length, TAIL_CAPACITY), 3))
        self._head_length = 0
        self._tails = np.empty((count, max(length, TAIL_CAPACITY), 3))
        self._tails[:, :length] = paths
        self._tail_length = length
        self._fold()

    def __len__(self) -> int:
        """Poses per path."""
        return self._head_length + self._tail_length

    @property
    def nbytes(self) -> int:
        """Memory the paths take."""
        return self._head.nbytes + self._tails.nbytes

    def append(self, poses: np.ndarray) -> None:
        """Add each particle's pose (K, 3) at the next scan."""
        if self._tail_length == self._tails.shape[1]:
            self._fold()
            if self._tail_length > self._tails.shape[1] // 2:
                grown = np.empty((len(self._tails), 2 * self._tails.shape[1], 3))
                grown[:, : self._tail_length] = self._tails[:, : self._tail_length]
                self._tails = grown
        self._tails[:, self._tail_length] = poses
        self._tail_length += 1

    def copy(self, source: int, target: int) -> None:
        """Particle ``target`` takes the path of particle ``source`` (resampling)."""
        self._tails[target, : self._tail_length] = self._tails[source, : self._tail_length]

    def of(self, particles: np.ndarray) -> np.ndarray:
        """The whole paths (len(particles), T, 3) of ``particles``."""
        head = self._head[: self._head_length]
        tails = self._tails[particles, : self._tail_length]
        return np.concatenate([np.broadcast_to(head, (len(tails), *head.shape)), tails], axis=1)

    def lineages(self, index: int) -> int:
        """How many distinct ancestors the particles have at pose ``index``, i.e. how many of that
        scan's particles still have descendants: resampling copies whole paths, so particles of
        one lineage agree on its poses, and poses drawn apart differ. One means the filter has
        kept a single hypothesis of everything before ``index`` (depletion)."""
        if not 0 <= index < len(self):
            raise IndexError(f"pose {index} of paths {len(self)} long")
        if index < self._head_length:
            return 1
        return len(np.unique(self._tails[:, index - self._head_length], axis=0))

    def _fold(self) -> None:
        """Move the poses at the start of the tails that all particles agree on to the head."""
        tails = self._tails[:, : self._tail_length]
        agree = (tails == tails[:1]).all(axis=(0, 2))
        shared = int(np.argmin(agree)) if not agree.all() else len(agree)
        if shared == 0:
            return
        if self._head_length + shared > len(self._head):
            grown = np.empty((2 * (self._head_length + shared), 3))
            grown[: self._head_length] = self._head[: self._head_length]
            self._head = grown
        self._head[self._head_length : self._head_length + shared] = tails[0, :shared]
        self._head_length += shared
        remaining = self._tail_length - shared
        self._tails[:, :remaining] = self._tails[:, shared : self._tail_length].copy()
        self._tail_length = remaining
