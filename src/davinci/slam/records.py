"""Task records: the plain bytes that map tasks and the reducer exchange (through HDFS on Hadoop).

A record is a NumPy ``.npz`` archive written with ``np.savez_compressed`` (ZIP, deflate = zlib):
one member ``meta`` holds UTF-8 JSON (kind, pass, island, config, statistics), the others are
plain arrays (poses float64, map tiles int8, ...). It is read with ``allow_pickle=False``,
so a record can carry no code, and any NumPy on any machine can open it.
"""

from __future__ import annotations

import io
import json
import zipfile
from collections.abc import Collection
from typing import Any

import numpy as np

FORMAT_VERSION = 3
"""3: particle maps travel as tile tables and the tiles they use (davinci.slam.tiles)."""


class RecordError(ValueError):
    """A task record that cannot be used: corrupt, of the wrong kind, or of another version."""


def encode_record(meta: dict[str, Any], arrays: dict[str, np.ndarray] | None = None) -> bytes:
    """Pack JSON-serialisable ``meta`` and named arrays into record bytes."""
    header = json.dumps({"format_version": FORMAT_VERSION, **meta}).encode()
    buffer = io.BytesIO()
    np.savez_compressed(buffer, meta=np.frombuffer(header, dtype=np.uint8), **(arrays or {}))
    return buffer.getvalue()


def decode_record(
    record: bytes, kind: str, members: Collection[str] | None = None
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Unpack bytes written by :func:`encode_record`, checking that it is a ``kind`` record.

    ``members`` names the arrays to unpack (default: all); the others are not even inflated, so
    that a reducer can rank many islands without holding all their maps.
    """
    try:
        with np.load(io.BytesIO(record), allow_pickle=False) as archive:
            wanted = archive.files if members is None else ["meta", *members]
            arrays = {name: archive[name] for name in wanted if name in archive.files}
        meta = json.loads(arrays.pop("meta").tobytes().decode())
    except (OSError, ValueError, KeyError, zipfile.BadZipFile) as error:
        raise RecordError(f"not a DAvinCi task record ({error})") from None
    if meta.get("format_version") != FORMAT_VERSION:
        raise RecordError(
            f"record format version {meta.get('format_version')}, expected {FORMAT_VERSION}"
        )
    if meta.get("kind") != kind:
        raise RecordError(f"expected a {kind!r} record, got {meta.get('kind')!r}")
    return meta, arrays
