"""rosbridge_suite's message-conversion test cases, ported to davinci.gateway.message_conversion.

The cases are those of rosbridge_library's ``test/internal/test_message_conversion.py`` (ROS 1
branch), one pytest case per type and value set there, written again against this module's API
(rosbridge's ``populate_instance``/``extract_values`` are ``json_to_message``/``message_to_json``
here). Each case converts the JSON (as given, and after a trip through ``json.dumps``/``loads``)
to a message, checks that it serialises and deserialises to itself, and that the JSON written
back equals what came in.

Where this module is stricter than rosbridge, on purpose, the case says so: rosbridge lets an
out-of-range integer through ``populate_instance`` and the case expects the ROS encoder to fail
later; here the conversion itself refuses it with a ConversionError naming the field (which the
gateway answers with a 400).

rosbridge_library's own test messages (TestChar, TestUInt8, ...) are generated here with genpy
from their one-line definitions, so that the cases run on the very field types they name.
"""

from __future__ import annotations

import base64
import json
import time
from typing import Any

import genpy
import genpy.dynamic
import pytest
from genpy.message import get_message_class
from std_msgs.msg import Header

from davinci.gateway.message_conversion import (
    ConversionError,
    binary_to_message,
    json_to_message,
    message_to_binary,
    message_to_json,
)

# rosbridge_library/msg/*.msg; "Header" is spelled std_msgs/Header, its catkin resolution.
TEST_MESSAGES = {
    "TestChar": "char[] data",
    "TestUInt8": "uint8[] data",
    "TestUInt8FixedSizeArray16": "uint8[16] data",
    "TestTimeArray": "time[] times",
    "TestDurationArray": "duration[] durations",
    "TestHeader": "std_msgs/Header header",
    "TestHeaderTwo": "std_msgs/Header header",
    "TestHeaderArray": "std_msgs/Header[] header",
}
# rosbridge's ros_primitive_types (ROS 1), the strings test_string_base_msg sends.
ROS_PRIMITIVE_TYPES = [
    "bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64",
    "uint64", "float32", "float64", "string",
]  # fmt: skip
ASSORTED_TYPES = [
    "geometry_msgs/Pose",
    "actionlib_msgs/GoalStatus",
    "geometry_msgs/WrenchStamped",
    "stereo_msgs/DisparityImage",
    "nav_msgs/OccupancyGrid",
    "geometry_msgs/Point32",
    "std_msgs/String",
    "trajectory_msgs/JointTrajectoryPoint",
    "diagnostic_msgs/KeyValue",
    "visualization_msgs/InteractiveMarkerUpdate",
    "nav_msgs/GridCells",
    "sensor_msgs/PointCloud2",
]


def message_class(type_name: str) -> type[genpy.Message]:
    if type_name.startswith("rosbridge_library/"):
        name = type_name.split("/")[1]
        definition = TEST_MESSAGES[name] + "\n"
        if "Header" in definition:
            definition += f"{'=' * 80}\nMSG: std_msgs/Header\n{Header._full_text}"
        return genpy.dynamic.generate_dynamic(type_name, definition)[type_name]
    found = get_message_class(type_name)
    assert found is not None, f"{type_name} is not installed (make setup installs it)"
    return found


def validate(message: genpy.Message) -> None:
    """Serialise and deserialise: the same bytes, the same JSON (rosbridge's validate_instance)."""
    data = message_to_binary(message)
    again = binary_to_message(type(message), data)
    assert message_to_binary(again) == data
    assert message_to_json(again) == message_to_json(message)


def json_forms(values: dict[str, Any]) -> list[dict[str, Any]]:
    return [values, json.loads(json.dumps(values))]


def round_trip(values: dict[str, Any], type_name: str) -> None:
    """rosbridge's do_test: JSON -> message -> JSON gives the same JSON."""
    cls = message_class(type_name)
    for given in json_forms(values):
        message = json_to_message(cls, given)
        validate(message)
        written = message_to_json(message)
        for back in json_forms(written):
            assert back == given


def primitive_round_trip(value: Any, type_name: str) -> None:
    """rosbridge's do_primitive_test: as do_test, and the field holds exactly ``value``."""
    cls = message_class(type_name)
    for given in json_forms({"data": value}):
        message = json_to_message(cls, given)
        assert message.data == value
        validate(message)
        for back in json_forms(message_to_json(message)):
            assert back == given and back["data"] == message.data


CASES: list[Any] = []


def case(name: str, *arguments: Any):
    def register(function):
        CASES.append(pytest.param(function, arguments, id=name))
        return function

    return register


# ---- test_int_primitives, test_bool_primitives, test_float_primitives ---------------------------

for width in (8, 16, 32, 64):

    @case(f"int_primitives-int{width}", f"std_msgs/Int{width}", range(-100, 100))
    @case(f"int_primitives-uint{width}", f"std_msgs/UInt{width}", range(0, 200))
    def int_primitives(type_name: str, values: range) -> None:
        for value in values:
            assert json_to_message(message_class(type_name), {"data": value}).data == value


@case("bool_primitives")
def bool_primitives() -> None:
    for value in (True, False):
        assert json_to_message(message_class("std_msgs/Bool"), {"data": value}).data is value


for float_type in ("Float32", "Float64"):

    @case(f"float_primitives-{float_type.lower()}", f"std_msgs/{float_type}")
    def float_primitives(type_name: str) -> None:
        for value in [0.12341234 + i for i in range(-100, 100)]:
            assert json_to_message(message_class(type_name), {"data": value}).data == value


# ---- test_float_special_cases: non-finite floats are written as null -----------------------------

for float_type in ("Float32", "Float64"):
    for special in ("inf", "-inf", "nan"):

        @case(f"float_special_cases-{float_type.lower()}-{special}", float_type, float(special))
        def float_special_cases(float_type: str, value: float) -> None:
            written = message_to_json(message_class(f"std_msgs/{float_type}")(data=value))
            assert written == {"data": None}
            assert json.dumps(written) == '{"data": null}'


# ---- test_signed_int_base_msgs, test_unsigned_int_base_msgs ------------------------------------

SIGNED = ["std_msgs/Byte", "std_msgs/Int8", "std_msgs/Int16", "std_msgs/Int32", "std_msgs/Int64"]
UNSIGNED = ["std_msgs/Char", "std_msgs/UInt8", "std_msgs/UInt16", "std_msgs/UInt32"]
UNSIGNED.append("std_msgs/UInt64")
SIGNED_VALUES = [
    (range(-127, 128), 0),
    ([-32767, 32767], 2),
    ([-2147483647, 2147483647], 3),
    ([-9223372036854775807, 9223372036854775807], 4),
]
UNSIGNED_VALUES = [
    (range(0, 256), 0),
    ([32767, 32768, 65535], 2),
    ([2147483647, 2147483648, 4294967295], 3),
    ([4294967296, 9223372036854775807, 9223372036854775808, 18446744073709551615], 4),
]
INTEGER_SETS = (("signed", SIGNED, SIGNED_VALUES), ("unsigned", UNSIGNED, UNSIGNED_VALUES))
for kind, types, value_sets in INTEGER_SETS:
    for values, too_narrow in value_sets:
        for type_name in types:
            fits = types.index(type_name) >= too_narrow
            label = f"{kind}_int_base_msgs-{type_name.split('/')[1]}-{values[0]}..{values[-1]}"

            @case(label, type_name, values, fits)
            def int_base_msgs(type_name: str, values: Any, fits: bool) -> None:
                for value in values:
                    if fits:
                        primitive_round_trip(value, type_name)
                    else:  # rosbridge: the encoder fails later; here the conversion refuses
                        with pytest.raises(ConversionError, match="out of range"):
                            primitive_round_trip(value, type_name)


# ---- test_bool_base_msg, test_string_base_msg ----------------------------------------------------

for flag in (True, False):
    case(f"bool_base_msg-{flag}", flag, "std_msgs/Bool")(primitive_round_trip)


@case("string_base_msg")
def string_base_msg() -> None:
    for text in ROS_PRIMITIVE_TYPES:
        primitive_round_trip(text, "std_msgs/String")


# ---- test_time_msg, test_time_msg_now, test_duration_msg -----------------------------------------

case("time_msg", {"data": {"secs": 3, "nsecs": 5}}, "std_msgs/Time")(round_trip)
case(
    "time_msg-array",
    {"times": [{"secs": 3, "nsecs": 5}, {"secs": 2, "nsecs": 7}]},
    "rosbridge_library/TestTimeArray",
)(round_trip)


@case("time_msg_now")
def time_msg_now() -> None:
    message = json_to_message(message_class("std_msgs/Time"), {"data": "now"})
    now = time.time()
    validate(message)
    written = message_to_json(message)
    assert set(written["data"]) == {"secs", "nsecs"}
    assert 0 < written["data"]["secs"] <= now


case("duration_msg", {"data": {"secs": 3, "nsecs": 5}}, "std_msgs/Duration")(round_trip)
case(
    "duration_msg-array",
    {"durations": [{"secs": 3, "nsecs": 5}, {"secs": 2, "nsecs": 7}]},
    "rosbridge_library/TestDurationArray",
)(round_trip)


# ---- test_header_msg ----------------------------------------------------------------------------

HEADER = {"seq": 5, "stamp": {"secs": 12347, "nsecs": 322304}, "frame_id": "2394dnfnlcx;v[p234j]"}
case("header_msg", HEADER, "std_msgs/Header")(round_trip)
case("header_msg-TestHeader", {"header": HEADER}, "rosbridge_library/TestHeader")(round_trip)
case("header_msg-TestHeaderTwo", {"header": HEADER}, "rosbridge_library/TestHeaderTwo")(round_trip)
case(
    "header_msg-TestHeaderArray",
    {"header": [HEADER, {**HEADER, "seq": 6}, {**HEADER, "seq": 7}]},
    "rosbridge_library/TestHeaderArray",
)(round_trip)


# ---- test_assorted_msgs: every field of default instances ---------------------------------------

for assorted in ASSORTED_TYPES:

    @case(f"assorted_msgs-{assorted}", assorted)
    def assorted_msgs(type_name: str) -> None:
        default = message_class(type_name)()
        written = message_to_json(default)
        round_trip(written, type_name)
        again = json_to_message(type(default), json.loads(json.dumps(written)))
        assert again == default


# ---- test_int8array: uint8[] and char[] as a list of ints or as base64 ---------------------------

for type_name, count in (("TestChar", 256), ("TestUInt8", 256), ("TestUInt8FixedSizeArray16", 16)):
    for form in ("list", "base64"):

        @case(f"int8array-{type_name}-{form}", type_name, count, form)
        def int8array(type_name: str, count: int, form: str) -> None:
            raw = bytes(range(count))
            data = list(raw) if form == "list" else base64.standard_b64encode(raw).decode("ascii")
            message = json_to_message(
                message_class(f"rosbridge_library/{type_name}"), {"data": data}
            )
            validate(message)
            assert message.data == raw


@pytest.mark.parametrize(("check", "arguments"), CASES)
def test_rosbridge_case(check, arguments) -> None:
    check(*arguments)


def test_every_rosbridge_case_is_ported() -> None:
    """rosbridge's 14 test methods, expanded over the types and value sets they loop over."""
    methods = {param.id.split("-")[0] for param in CASES}
    assert methods == {
        "int_primitives", "bool_primitives", "float_primitives", "float_special_cases",
        "signed_int_base_msgs", "unsigned_int_base_msgs", "bool_base_msg", "string_base_msg",
        "time_msg", "time_msg_now", "duration_msg", "header_msg", "assorted_msgs", "int8array",
    }  # fmt: skip
    assert len(CASES) == 87
