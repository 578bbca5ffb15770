"""Names that become path segments in the store: validated, so no name can escape its folder.

Robot names follow :mod:`davinci.names`; store keys are checked segment by segment here.
"""

from __future__ import annotations

import re

from davinci.names import NAME_PATTERN, InvalidNameError, validate_name

SEGMENT = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}$")
ROBOT = NAME_PATTERN


def validate_robot(name: str) -> str:
    """A robot name, as everywhere in DAvinCi (:func:`davinci.names.validate_name`)."""
    return validate_name("robot", name)


def validate_key(key: str) -> str:
    """A relative store key ``a/b/c``: each segment safe, no ``..``, no leading dot or slash."""
    parts = key.split("/") if isinstance(key, str) else []
    bad = [part for part in parts if not SEGMENT.match(part) or part.strip(".") == ""]
    if not parts or bad:
        raise InvalidNameError(
            f"invalid store key {key!r}: segments must start with a letter, digit or '_' and "
            "hold only letters, digits, '_', '-' or '.' (no '..', empty or hidden segments)"
        )
    return key


def validate_entry_name(name: str) -> str:
    """``name`` if it names a file directly in a folder (hidden names allowed: temporary files)."""
    if not name or "/" in name or name in (".", ".."):
        raise ValueError(f"not a file name in a folder: {name!r}")
    return name
