"""Bag uploads: spooled to disk as they arrive, validated whole, then committed to the store.

Nothing reaches the store before the bag has been checked: it must open with rosbags and hold
the robot's laser scans and odometry that a map can be built from (davinci.io.validity, the rules
map jobs apply too), else the upload is refused with the reason and the spooled file is deleted.
"""

from __future__ import annotations

import hashlib
import shutil
import uuid
from pathlib import Path

from davinci.io import open_scan_stream
from davinci.io.errors import DataError
from davinci.io.validity import check_usable
from davinci.store import BagRecord, BagStore
from davinci.store.bag_store import BagOfAnotherRobot
from davinci.store.writer import process_running


class UploadTooLarge(ValueError):
    def __init__(self, limit: int) -> None:
        self.limit = limit
        super().__init__(f"upload exceeds the limit of {limit} bytes")


class InvalidBag(ValueError):
    """An uploaded bag that cannot be stored; the message says what is wrong with it."""


class SpooledUpload:
    """A bag arriving in chunks, written to ``spool_dir`` with its size and SHA-256 tracked."""

    def __init__(self, spool_dir: Path, limit: int) -> None:
        spool_dir.mkdir(parents=True, exist_ok=True)
        self.path = spool_dir / f"{uuid.uuid4().hex}.bag"
        self.limit = limit
        self.size = 0
        self._digest = hashlib.sha256()
        self._file = open(self.path, "wb")  # noqa: SIM115 - closed by close() or discard()

    def write(self, chunk: bytes) -> None:
        self.size += len(chunk)
        if self.size > self.limit:
            raise UploadTooLarge(self.limit)
        self._digest.update(chunk)
        self._file.write(chunk)

    @property
    def sha256(self) -> str:
        return self._digest.hexdigest()

    def close(self) -> None:
        self._file.close()

    def discard(self) -> None:
        self._file.close()
        self.path.unlink(missing_ok=True)


def sweep_spool(spool_root: Path) -> list[str]:
    """Delete the spool folders (``<spool_root>/<pid>/``) of gateway processes that are gone, and
    loose files of older gateways; returns what was deleted."""
    removed = []
    for entry in sorted(spool_root.glob("*")) if spool_root.is_dir() else []:
        if entry.is_dir() and entry.name.isdigit() and process_running(int(entry.name)):
            continue
        if entry.is_dir():
            shutil.rmtree(entry)
        else:
            entry.unlink()
        removed.append(str(entry))
    return removed


def commit_bag(
    store: BagStore, robot: str, upload: SpooledUpload, uploader: str, max_jump_m: float
) -> tuple[BagRecord, bool]:
    """Validate the spooled bag, then put it in the store; (record, newly stored). InvalidBag if
    the bag is unusable, BagOfAnotherRobot if its content is another robot's. Validation comes
    before the store is asked about duplicates, so a bag is never matched (and its record
    shown) before it has passed as ``robot``'s. The spooled file is deleted either way."""
    upload.close()
    try:
        if upload.size == 0:
            raise InvalidBag("the request body is empty: send the bag file as the body")
        try:
            check_usable(open_scan_stream(upload.path, robot=robot), max_jump_m)
            return store.add(robot, upload.path, uploader=uploader)
        except BagOfAnotherRobot:
            raise
        except DataError as error:
            raise InvalidBag(f"uploaded bag: {error.problem}") from None
    finally:
        upload.discard()
