"""ROS messages <-> JSON for every message and service type, in rosbridge's conventions.

The one place where the gateway turns HTTP bodies into ROS messages and back (rosbridge_suite's
``message_conversion`` plays the same role). A rosbridge or roslibjs client's JSON is accepted
as rosbridge (ROS 1) accepts it, and written as rosbridge writes it
(test/gateway/test_rosbridge_conformance.py ports rosbridge's own test cases):

- a message is a JSON object with one member per field; nested messages are nested objects and
  arrays of messages are arrays of objects;
- ``time`` and ``duration`` are ``{"secs": int, "nsecs": int}`` (either may be left out: 0); a
  ``time`` may also be the string ``"now"``, the current ROS time; a ``std_msgs/Header`` whose
  ``stamp`` is left out is stamped now, as rosbridge stamps it;
- ``uint8[]`` and ``char[]`` (fixed or variable length) are written as base64 strings, since they
  carry bytes (images, serialised payloads), and read from base64 or from a JSON array of
  integers 0..255; every other array is a JSON array;
- non-finite floats, which JSON cannot spell, are written as ``null`` (rosbridge's choice; NaN
  and the infinities then read alike); ``lossless_floats=True`` writes the strings ``"NaN"``,
  ``"Infinity"`` and ``"-Infinity"`` instead. Both strings and ``null`` (as NaN) are read.

Stricter than rosbridge, on purpose (rosbridge passes such values on and lets the ROS encoder
fail, or silently truncates): integers are range-checked for their width, floats must fit their
width (``float32`` overflows at 3.4e38), fixed-length arrays must have their length, ``bool``
only takes ``true``/``false``. A JSON request may leave fields out (they keep the message's
defaults) but may not name a field the type does not have. Every error is a
:class:`ConversionError` naming the field's path, e.g. ``request.start.secs``. The ROS binary
form is genpy's serialisation, unchanged.
"""

from __future__ import annotations

import base64
import binascii
import io
import math
import re
import struct
import time
from typing import Any

import genpy
import rospy
from genpy.message import get_message_class, get_service_class

INTEGER_RANGES: dict[str, tuple[int, int]] = {
    "byte": (-(2**7), 2**7 - 1),
    "int8": (-(2**7), 2**7 - 1),
    "char": (0, 2**8 - 1),
    "uint8": (0, 2**8 - 1),
    "int16": (-(2**15), 2**15 - 1),
    "uint16": (0, 2**16 - 1),
    "int32": (-(2**31), 2**31 - 1),
    "uint32": (0, 2**32 - 1),
    "int64": (-(2**63), 2**63 - 1),
    "uint64": (0, 2**64 - 1),
}
FLOAT_TYPES = ("float32", "float64")
BYTE_ARRAY_ELEMENTS = ("uint8", "char")
TIME_TYPES: dict[str, type[genpy.TVal]] = {"time": genpy.Time, "duration": genpy.Duration}
# secs of a time is uint32 and of a duration int32 on the wire; nsecs is int32 for both.
TIME_SECS_RANGE = {"time": INTEGER_RANGES["uint32"], "duration": INTEGER_RANGES["int32"]}
NON_FINITE = {"NaN": math.nan, "Infinity": math.inf, "-Infinity": -math.inf}
FLOAT32_PACKING = struct.Struct("<f")
HEADER_TYPES = ("std_msgs/Header", "Header")
ARRAY_TYPE = re.compile(r"(?P<element>.+)\[(?P<length>\d*)\]")


class ConversionError(ValueError):
    """A value that does not fit its ROS field; the message names the field's path."""

    def __init__(self, path: str, problem: str) -> None:
        self.path = path
        self.problem = problem
        super().__init__(f"{path}: {problem}")


def message_type(type_name: str) -> type[genpy.Message]:
    """The generated class of ``pkg/Type``; ConversionError if no such message is installed."""
    found = get_message_class(type_name) if "/" in type_name else None
    if found is None:
        raise ConversionError(type_name, "no such ROS message type is installed")
    return found


def service_type(type_name: str) -> type:
    """The generated class of the service ``pkg/Type`` (``_request_class``, ``_response_class``)."""
    found = get_service_class(type_name) if "/" in type_name else None
    if found is None:
        raise ConversionError(type_name, "no such ROS service type is installed")
    return found


# ---- ROS -> JSON ------------------------------------------------------------------------------


def message_to_json(message: genpy.Message, lossless_floats: bool = False) -> dict[str, Any]:
    """A JSON-ready dict of ``message`` in rosbridge's conventions; ``lossless_floats`` writes
    non-finite floats as ``"NaN"``/``"Infinity"``/``"-Infinity"`` instead of ``null``."""
    return {
        name: _value_to_json(getattr(message, name), slot_type, lossless_floats)
        for name, slot_type in zip(message.__slots__, message._slot_types, strict=True)
    }


def _value_to_json(value: Any, slot_type: str, lossless_floats: bool) -> Any:
    array = ARRAY_TYPE.fullmatch(slot_type)
    if array:
        element = array["element"]
        if element in BYTE_ARRAY_ELEMENTS:
            raw = value if isinstance(value, bytes | bytearray) else bytes(value)
            return base64.b64encode(raw).decode("ascii")
        return [_value_to_json(item, element, lossless_floats) for item in value]
    if slot_type in TIME_TYPES:
        return {"secs": value.secs, "nsecs": value.nsecs}
    if slot_type in FLOAT_TYPES:
        if math.isfinite(value):
            return value
        return _non_finite_name(value) if lossless_floats else None
    if isinstance(value, genpy.Message):
        return message_to_json(value, lossless_floats)
    return value


def _non_finite_name(value: float) -> str:
    if math.isnan(value):
        return "NaN"
    return "Infinity" if value > 0 else "-Infinity"


# ---- JSON -> ROS ------------------------------------------------------------------------------


def json_to_message(
    message_class: type[genpy.Message], values: Any, path: str = "message"
) -> genpy.Message:
    """A ``message_class`` instance with the fields given in ``values`` (a JSON object)."""
    if not isinstance(values, dict):
        raise ConversionError(path, f"expected a JSON object for {message_class._type}")
    message = message_class()
    slot_types = dict(zip(message.__slots__, message._slot_types, strict=True))
    unknown = sorted(set(values) - set(slot_types))
    if unknown:
        raise ConversionError(
            path,
            f"{message_class._type} has no field(s) {', '.join(unknown)} "
            f"(fields: {', '.join(message.__slots__) or 'none'})",
        )
    if message_class._type in HEADER_TYPES and "stamp" not in values:
        message.stamp = ros_now()
    for name, value in values.items():
        setattr(message, name, _value_from_json(value, slot_types[name], f"{path}.{name}"))
    return message


def ros_now() -> genpy.Time:
    """The current ROS time (simulated time too), or the wall clock outside a ROS node."""
    if rospy.rostime.is_rostime_initialized():
        return rospy.get_rostime()
    return genpy.Time.from_sec(time.time())


def _value_from_json(value: Any, slot_type: str, path: str) -> Any:
    array = ARRAY_TYPE.fullmatch(slot_type)
    if array:
        return _array_from_json(value, array["element"], array["length"], path)
    if slot_type in INTEGER_RANGES:
        return _integer(value, slot_type, path)
    if slot_type in FLOAT_TYPES:
        return _float(value, slot_type, path)
    if slot_type == "bool":
        if not isinstance(value, bool):
            raise ConversionError(path, f"expected true or false, got {_describe(value)}")
        return value
    if slot_type == "string":
        if not isinstance(value, str):
            raise ConversionError(path, f"expected a string, got {_describe(value)}")
        return value
    if slot_type in TIME_TYPES:
        return _time(value, slot_type, path)
    return json_to_message(message_type(_qualified(slot_type)), value, path)


def _array_from_json(value: Any, element: str, length: str, path: str) -> Any:
    if element in BYTE_ARRAY_ELEMENTS and isinstance(value, str):
        try:
            items: Any = base64.b64decode(value, validate=True)
        except binascii.Error as error:
            raise ConversionError(path, f"invalid base64: {error}") from None
    elif not isinstance(value, list):
        expected = (
            "base64 text or a JSON array" if element in BYTE_ARRAY_ELEMENTS else "a JSON array"
        )
        raise ConversionError(path, f"expected {expected} of {element}, got {_describe(value)}")
    else:
        items = [_value_from_json(item, element, f"{path}[{i}]") for i, item in enumerate(value)]
        if element in BYTE_ARRAY_ELEMENTS:
            items = bytes(items)  # genpy's type for uint8[] and char[], as base64 gives it
    if length and len(items) != int(length):
        raise ConversionError(path, f"expected exactly {length} elements, got {len(items)}")
    return items


def _integer(value: Any, slot_type: str, path: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConversionError(path, f"expected an integer ({slot_type}), got {_describe(value)}")
    low, high = INTEGER_RANGES[slot_type]
    if not low <= value <= high:
        raise ConversionError(path, f"{value} is out of range for {slot_type} ({low}..{high})")
    return value


def _float(value: Any, slot_type: str, path: str) -> float:
    if value is None:  # how rosbridge (and message_to_json by default) writes a non-finite float
        return math.nan
    if isinstance(value, str) and value in NON_FINITE:
        return NON_FINITE[value]
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConversionError(path, f"expected a number ({slot_type}), got {_describe(value)}")
    try:
        number = float(value)
        if slot_type == "float32":
            FLOAT32_PACKING.pack(number)  # what the ROS encoder does with it
    except OverflowError:
        raise ConversionError(path, f"{value!r} is out of range for {slot_type}") from None
    return number


def _time(value: Any, slot_type: str, path: str) -> genpy.TVal:
    if slot_type == "time" and value == "now":
        return ros_now()
    if not isinstance(value, dict) or set(value) - {"secs", "nsecs"}:
        now = ' or "now"' if slot_type == "time" else ""
        raise ConversionError(
            path, f'expected {{"secs": int, "nsecs": int}}{now}, got {_describe(value)}'
        )
    secs = value.get("secs", 0)
    nsecs = value.get("nsecs", 0)
    for name, number, (low, high) in (
        ("secs", secs, TIME_SECS_RANGE[slot_type]),
        ("nsecs", nsecs, INTEGER_RANGES["int32"]),
    ):
        if isinstance(number, bool) or not isinstance(number, int):
            raise ConversionError(f"{path}.{name}", f"expected an integer, got {_describe(number)}")
        if not low <= number <= high:
            raise ConversionError(f"{path}.{name}", f"{number} is out of range ({low}..{high})")
    return TIME_TYPES[slot_type](secs, nsecs)


def _qualified(slot_type: str) -> str:
    # genpy spells std_msgs/Header as "Header" in some definitions.
    return "std_msgs/Header" if slot_type == "Header" else slot_type


def _describe(value: Any) -> str:
    text = repr(value)
    return f"{type(value).__name__} {text if len(text) <= 40 else text[:37] + '...'}"


# ---- the ROS binary form ----------------------------------------------------------------------


def message_to_binary(message: genpy.Message) -> bytes:
    """The ROS 1 wire serialisation of ``message`` (what rosbag stores and TCPROS sends)."""
    buffer = io.BytesIO()
    try:
        message.serialize(buffer)
    except (genpy.SerializationError, TypeError, ValueError, OverflowError, struct.error) as error:
        raise ConversionError(message._type, f"cannot serialise: {error}") from None
    return buffer.getvalue()


def binary_to_message(message_class: type[genpy.Message], data: bytes) -> genpy.Message:
    """``message_class`` from its ROS 1 wire serialisation; ConversionError if it does not fit."""
    message = message_class()
    try:
        message.deserialize(data)
    except (genpy.DeserializationError, ValueError, IndexError) as error:
        raise ConversionError(
            message_class._type, f"not a serialised {message_class._type}: {error}"
        ) from None
    if message_to_binary(message) != data:
        # genpy reads past the end of a short buffer without noticing and ignores trailing bytes;
        # only a body that serialises back to itself is exactly one message.
        raise ConversionError(
            message_class._type,
            f"{len(data)} bytes is not a serialised {message_class._type} "
            "(truncated, or trailing data)",
        )
    return message
