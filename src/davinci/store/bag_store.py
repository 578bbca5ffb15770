"""The bag store: bags of every robot, by day, with their metadata; and files for map versions.

Layout (under the area's root; on HDFS the root is ``/davinci``)::

    bags/<robot>/<YYYY-MM-DD>/<bag_id>.bag    the bag, byte for byte
    bags/<robot>/<YYYY-MM-DD>/<bag_id>.json   its BagRecord (written last: it commits the bag)
    bags/_by_id/<bag_id>                      "<robot>/<YYYY-MM-DD>": find a bag by id
    maps/<name>/<version>/<file>              map versions (put_tree / get_tree)

``bag_id`` is the first 16 hex digits of the sha256 and the day is the UTC date of the bag's
first message, so where a bag goes follows from its content: putting identical content again is
a no-op that returns the stored record.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import BinaryIO

from davinci.io.errors import DataError
from davinci.store.area import FileArea
from davinci.store.bag_info import read_bag_info
from davinci.store.names import ROBOT, validate_key, validate_robot
from davinci.store.record import BagRecord, day_of
from davinci.store.writer import writer_gone, writer_tag

BAGS = "bags"
IDS = f"{BAGS}/_by_id"  # no robot name starts with "_"
ID_LENGTH = 16
CLAIM_WAIT_S = 60.0
"""Seconds a writer waits for the record of a bag another writer claimed before taking over."""
DEBRIS_AGE_S = 120.0


class BagOfAnotherRobot(DataError):
    """The content is already stored as another robot's bag (one content, one owner)."""


class BagStore:
    def __init__(self, area: FileArea) -> None:
        self.area = area

    @property
    def location(self) -> str:
        return self.area.location

    # -- bags ------------------------------------------------------------------------------

    def put(self, robot: str, local_path: str | Path, uploader: str = "") -> BagRecord:
        """Store the bag at ``local_path`` for ``robot``; DataError if it is not a usable bag."""
        return self.add(robot, local_path, uploader)[0]

    def add(self, robot: str, local_path: str | Path, uploader: str = "") -> tuple[BagRecord, bool]:
        """Store the bag at ``local_path`` for ``robot``: (its record, whether it was new).

        One content is one record, however many writers race: each first claims the bag's id
        (``_by_id/<bag_id>``, created only if absent), and the one that gets it stores the
        bag; the others wait for its record. BagOfAnotherRobot if the content is another
        robot's bag; DataError if it is not a usable bag.
        """
        validate_robot(robot)
        info = read_bag_info(local_path)
        bag_id = info.sha256[:ID_LENGTH]
        folder = f"{BAGS}/{robot}/{day_of(info.start)}"
        claim = f"{folder.removeprefix(f'{BAGS}/')}\n{writer_tag()}".encode()
        deadline = time.monotonic() + CLAIM_WAIT_S
        while not self.area.create_exclusive(f"{IDS}/{bag_id}", claim):
            existing = self.get(bag_id)
            if existing is not None:
                if existing.robot != robot:
                    raise BagOfAnotherRobot(
                        local_path, "the bag is already stored for another robot"
                    )
                return existing, False
            if time.monotonic() > deadline:  # a claim whose writer died: debris, taken over
                self.area.remove(f"{IDS}/{bag_id}")
                deadline = time.monotonic() + CLAIM_WAIT_S
            time.sleep(0.05)
        record = BagRecord(
            bag_id=bag_id,
            robot=robot,
            path=f"{folder}/{bag_id}.bag",
            sha256=info.sha256,
            size=info.size,
            topics=info.topics,
            start=info.start,
            end=info.end,
            uploader=uploader,
            uploaded=time.time(),
        )
        try:
            self.area.write_atomic(record.path, Path(local_path))
            self.area.write_atomic(f"{folder}/{bag_id}.json", record.to_json().encode())
        except BaseException:
            self.area.remove(f"{IDS}/{bag_id}")
            raise
        return record, True

    def remove_debris(self, older_than_s: float = DEBRIS_AGE_S) -> list[str]:
        """Delete what writers killed mid-way left behind (hidden temporary files, bags with no
        record, id claims with no record); returns the keys.

        An entry goes at once when it carries the tag of a writer of this host that is gone
        (davinci.store.writer), else once untouched for ``older_than_s``: a writer that is still
        at work, in another process or on another host, is safe from the sweep.
        """
        claims = {
            bag_id: self._claim(bag_id) if not bag_id.startswith(".") else bag_id
            for bag_id in self.area.ages(IDS)
        }
        removed = []

        def sweep(folder: str, name: str, age: float, tag: str) -> None:
            if age > older_than_s or writer_gone(tag):
                self.area.remove_entry(folder, name)
                removed.append(f"{folder}/{name}")

        for robot in self.area.list_dir(BAGS):
            if not ROBOT.fullmatch(robot):
                continue
            for day in self.area.list_dir(f"{BAGS}/{robot}"):
                folder = f"{BAGS}/{robot}/{day}"
                ages = self.area.ages(folder)
                for name, age in ages.items():
                    stem = name.removesuffix(".bag")
                    if name.startswith("."):
                        sweep(folder, name, age, name)
                    elif name.endswith(".bag") and f"{stem}.json" not in ages:
                        sweep(folder, name, age, claims.get(stem, ""))
        for bag_id, age in self.area.ages(IDS).items():
            if bag_id.startswith(".") or self.get(bag_id) is None:
                sweep(IDS, bag_id, age, claims.get(bag_id, ""))
        return removed

    def _claim(self, bag_id: str) -> str:
        try:
            return self.area.read_bytes(f"{IDS}/{bag_id}").decode(errors="replace")
        except FileNotFoundError:
            return ""

    def get(self, bag_id: str) -> BagRecord | None:
        """The record of ``bag_id``, or None if the store has no such bag."""
        if not isinstance(bag_id, str) or len(bag_id) != ID_LENGTH or not _is_hex(bag_id):
            return None
        try:
            if not self.area.exists(f"{IDS}/{bag_id}"):
                return None
            folder = self.area.read_bytes(f"{IDS}/{bag_id}").decode().split("\n", 1)[0]
            metadata = f"{BAGS}/{folder}/{bag_id}.json"
            if not self.area.exists(metadata):
                return None  # claimed, not yet (or never, if its writer died) committed
            return BagRecord.from_json(self.area.read_bytes(metadata).decode())
        except FileNotFoundError:
            return None

    def metadata(self, bag_id: str) -> BagRecord:
        """Like :meth:`get`, but a missing bag is a KeyError naming it."""
        record = self.get(bag_id)
        if record is None:
            raise KeyError(f"no bag {bag_id!r} in the store at {self.location}")
        return record

    def open(self, bag_id: str) -> BinaryIO:
        """The stored bag's bytes, as a binary file object."""
        return self.area.open_read(self.metadata(bag_id).path)

    def fetch(self, bag_id: str, local_path: str | Path) -> Path:
        """Copy the stored bag to ``local_path`` (its folder must exist); returns the path."""
        local_path = Path(local_path)
        self.area.download(self.metadata(bag_id).path, local_path)
        return local_path

    def list(
        self, robot: str | None = None, start: float | None = None, end: float | None = None
    ) -> list[BagRecord]:
        """Bags of ``robot`` (every robot when None) whose time span meets [start, end]."""
        if robot is not None:
            robots = [validate_robot(robot)]
        else:
            robots = [name for name in self.area.list_dir(BAGS) if ROBOT.fullmatch(name)]
        last_day = day_of(end) if end is not None else None
        records = []
        for name in robots:
            for day in self.area.list_dir(f"{BAGS}/{name}"):
                if last_day is not None and day > last_day:
                    continue  # every bag in it starts after `end`
                folder = f"{BAGS}/{name}/{day}"
                for entry in self.area.list_dir(folder):
                    if entry.endswith(".json"):
                        record = BagRecord.from_json(
                            self.area.read_bytes(f"{folder}/{entry}").decode()
                        )
                        if record.overlaps(start, end):
                            records.append(record)
        return sorted(records, key=lambda record: (record.start, record.bag_id))

    # -- files for map versions and other blobs -----------------------------------------------

    def put_blob(self, key: str, data: bytes | Path) -> None:
        """Store ``data`` at ``key`` (e.g. ``maps/intel/3/map.pgm``), atomically."""
        self.area.write_atomic(self._blob_key(key), data)

    def get_blob(self, key: str) -> bytes:
        key = self._blob_key(key)
        if not self.area.exists(key):
            raise KeyError(f"no file {key!r} in the store at {self.location}")
        return self.area.read_bytes(key)

    def list_keys(self, prefix: str) -> list[str]:
        """Keys of the folders two levels below ``prefix`` (``maps`` -> ``maps/<name>/<ver>``)."""
        prefix = self._blob_key(prefix)
        return [
            f"{prefix}/{name}/{version}"
            for name in self.area.list_dir(prefix)
            for version in self.area.list_dir(f"{prefix}/{name}")
        ]

    def put_tree(self, key: str, local_dir: str | Path) -> None:
        """Every file under ``local_dir`` to ``key/<relative path>``."""
        local_dir = Path(local_dir)
        for path in sorted(p for p in local_dir.rglob("*") if p.is_file()):
            self.put_blob(f"{key}/{path.relative_to(local_dir).as_posix()}", path)

    def get_tree(self, key: str, local_dir: str | Path) -> None:
        """Every file under ``key`` into ``local_dir`` (created), keeping relative paths."""
        key = self._blob_key(key)
        local_dir = Path(local_dir)
        local_dir.mkdir(parents=True, exist_ok=True)
        for name in self.area.list_dir(key):
            if self.area.is_dir(f"{key}/{name}"):
                self.get_tree(f"{key}/{name}", local_dir / name)
            else:
                self.area.download(f"{key}/{name}", local_dir / name)

    @staticmethod
    def _blob_key(key: str) -> str:
        validate_key(key)
        if key == BAGS or key.startswith(f"{BAGS}/"):
            raise ValueError(f"{key!r}: the bags/ folder is written only by BagStore.put")
        return key


def _is_hex(text: str) -> bool:
    return all(c in "0123456789abcdef" for c in text)
