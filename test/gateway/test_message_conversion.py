"""JSON <-> ROS conversion on every field type, with the real generated message classes."""

from __future__ import annotations

import base64
import math
import time

import genpy
import pytest
from geometry_msgs.msg import Point, Pose, Quaternion, TransformStamped
from nav_msgs.msg import OccupancyGrid, Odometry
from sensor_msgs.msg import CameraInfo, Image, LaserScan
from std_msgs import msg as std
from tf2_msgs.msg import TFMessage

from davinci.gateway.message_conversion import (
    INTEGER_RANGES,
    ConversionError,
    binary_to_message,
    json_to_message,
    message_to_binary,
    message_to_json,
    message_type,
    service_type,
)
from davinci.msg import BagInfo, JobStatus
from davinci.srv import ListBags, ListBagsResponse

INTEGER_MESSAGES = {
    "int8": std.Int8,
    "uint8": std.UInt8,
    "int16": std.Int16,
    "uint16": std.UInt16,
    "int32": std.Int32,
    "uint32": std.UInt32,
    "int64": std.Int64,
    "uint64": std.UInt64,
    "byte": std.Byte,
    "char": std.Char,
}


def round_trip(message: genpy.Message) -> genpy.Message:
    """JSON (lossless) and back, and binary and back: both must give the message unchanged."""
    as_json = message_to_json(message, lossless_floats=True)
    again = json_to_message(type(message), as_json)
    assert message_to_binary(again) == message_to_binary(message)
    assert binary_to_message(type(message), message_to_binary(message)) == again
    return again


@pytest.mark.parametrize("ros_type", sorted(INTEGER_MESSAGES))
def test_integers_of_every_width_at_their_limits(ros_type):
    low, high = INTEGER_RANGES[ros_type]
    message_class = INTEGER_MESSAGES[ros_type]
    assert message_class._slot_types == [ros_type]
    for value in (low, high, 0 if low == 0 else -1):
        assert message_to_json(round_trip(message_class(data=value))) == {"data": value}
    for wrong in (low - 1, high + 1):
        with pytest.raises(ConversionError, match=rf"message\.data: {wrong} is out of range"):
            json_to_message(message_class, {"data": wrong})
    for not_integer in (1.5, "3", True, None):
        with pytest.raises(ConversionError, match=r"message\.data: expected an integer"):
            json_to_message(message_class, {"data": not_integer})


def test_bool_takes_only_true_or_false():
    assert message_to_json(round_trip(std.Bool(data=True))) == {"data": True}
    for wrong in (1, 0, "true", None):
        with pytest.raises(ConversionError, match="expected true or false"):
            json_to_message(std.Bool, {"data": wrong})


@pytest.mark.parametrize("message_class", [std.Float32, std.Float64])
def test_floats_including_non_finite(message_class):
    assert json_to_message(message_class, {"data": 2}).data == 2.0
    assert message_to_json(json_to_message(message_class, {"data": 0.25})) == {"data": 0.25}
    for name in ("NaN", "Infinity", "-Infinity"):
        value = json_to_message(message_class, {"data": name}).data
        assert not math.isfinite(value)
        # rosbridge writes null; the lossless option keeps which non-finite value it was
        assert message_to_json(message_class(data=value)) == {"data": None}
        assert message_to_json(message_class(data=value), lossless_floats=True) == {"data": name}
    assert math.isnan(json_to_message(message_class, {"data": None}).data)  # null reads back
    for wrong in ("1.0", True, [1.0]):
        with pytest.raises(ConversionError, match="expected a number"):
            json_to_message(message_class, {"data": wrong})
    with pytest.raises(ConversionError, match=r"message\.data: \d+ is out of range"):
        json_to_message(message_class, {"data": 10**400})


def test_a_float_must_fit_its_width():
    """1e39 is a fine float64 but no float32: a clear error, never the encoder's OverflowError."""
    with pytest.raises(ConversionError, match=r"message\.data: 1e\+39 is out of range for float32"):
        json_to_message(std.Float32, {"data": 1e39})
    assert round_trip(json_to_message(std.Float64, {"data": 1e39})).data == 1e39
    largest = 3.4028234663852886e38
    assert round_trip(json_to_message(std.Float32, {"data": -largest})).data == -largest
    with pytest.raises(ConversionError, match="cannot serialise"):
        message_to_binary(std.Float32(data=1e39))  # built in code, not from JSON


def test_strings_are_unicode_text():
    text = "Gang 1. Stock, Küche ⌂"
    assert message_to_json(round_trip(std.String(data=text))) == {"data": text}
    with pytest.raises(ConversionError, match="expected a string"):
        json_to_message(std.String, {"data": 5})


def test_time_and_duration_as_secs_nsecs():
    stamp = json_to_message(std.Time, {"data": {"secs": 1700000000, "nsecs": 999999999}})
    assert stamp.data == genpy.Time(1700000000, 999999999)
    assert message_to_json(round_trip(stamp)) == {"data": {"secs": 1700000000, "nsecs": 999999999}}
    duration = json_to_message(std.Duration, {"data": {"secs": -5, "nsecs": 250}})
    assert isinstance(duration.data, genpy.Duration)
    assert message_to_json(round_trip(duration)) == {"data": {"secs": -5, "nsecs": 250}}
    with pytest.raises(ConversionError, match=r"message\.data\.secs: -1 is out of range"):
        json_to_message(std.Time, {"data": {"secs": -1, "nsecs": 0}})
    with pytest.raises(ConversionError, match=r'expected \{"secs": int, "nsecs": int\}'):
        json_to_message(std.Time, {"data": 12.5})
    with pytest.raises(ConversionError, match=r"message\.data\.nsecs: expected an integer"):
        json_to_message(std.Time, {"data": {"secs": 1, "nsecs": 0.5}})
    assert json_to_message(std.Time, {"data": {"nsecs": 7}}).data == genpy.Time(0, 7)


def test_now_and_headers_are_stamped_as_rosbridge_does():
    before = time.time()
    now = json_to_message(std.Time, {"data": "now"}).data
    assert before - 1 <= now.to_sec() <= time.time() + 1
    with pytest.raises(ConversionError, match='or "now"'):
        json_to_message(std.Time, {"data": "yesterday"})
    with pytest.raises(ConversionError, match=r'expected \{"secs": int, "nsecs": int\}, got'):
        json_to_message(std.Duration, {"data": "now"})  # rosbridge has no "now" duration
    stamped = json_to_message(Odometry, {"header": {"frame_id": "robot1/odom"}}).header
    assert before - 1 <= stamped.stamp.to_sec() <= time.time() + 1
    given = json_to_message(Odometry, {"header": {"stamp": {"secs": 3, "nsecs": 0}}}).header
    assert given.stamp == genpy.Time(3, 0)
    assert json_to_message(Odometry, {}).header.stamp == genpy.Time()  # no header: untouched


def test_fixed_and_variable_arrays():
    info = json_to_message(
        CameraInfo, {"K": list(range(9)), "D": [0.1, 0.2], "distortion_model": "x"}
    )
    assert list(info.K) == [float(i) for i in range(9)] and list(info.D) == [0.1, 0.2]
    as_json = message_to_json(round_trip(info))
    assert as_json["K"] == [float(i) for i in range(9)] and as_json["P"] == [0.0] * 12
    with pytest.raises(ConversionError, match=r"message\.K: expected exactly 9 elements, got 8"):
        json_to_message(CameraInfo, {"K": [0.0] * 8})
    with pytest.raises(ConversionError, match=r"message\.D\[1\]: expected a number"):
        json_to_message(CameraInfo, {"D": [0.0, "x"]})
    with pytest.raises(ConversionError, match="expected a JSON array"):
        json_to_message(CameraInfo, {"D": 1.0})
    scan = round_trip(json_to_message(LaserScan, {"ranges": [1.0, "Infinity", 2.5]}))
    assert message_to_json(scan)["ranges"] == [1.0, None, 2.5]
    assert message_to_json(scan, lossless_floats=True)["ranges"] == [1.0, "Infinity", 2.5]
    grid = round_trip(json_to_message(OccupancyGrid, {"data": [-1, 0, 100, 127, -128]}))
    assert message_to_json(grid)["data"] == [-1, 0, 100, 127, -128]
    with pytest.raises(ConversionError, match=r"message\.data\[0\]: 128 is out of range"):
        json_to_message(OccupancyGrid, {"data": [128]})
    names = json_to_message(BagInfo, {"topics": ["/a", "/b"], "message_counts": [1, 2**32 - 1]})
    assert message_to_json(round_trip(names))["topics"] == ["/a", "/b"]


def test_uint8_arrays_are_written_as_base64_and_read_from_base64_or_ints():
    pixels = bytes(range(256))
    image = json_to_message(Image, {"data": base64.b64encode(pixels).decode(), "encoding": "mono8"})
    assert image.data == pixels
    assert message_to_json(round_trip(image))["data"] == base64.b64encode(pixels).decode()
    # genpy may hold uint8[] as a list of ints before serialisation; it still goes out as base64
    assert message_to_json(Image(data=[1, 2, 3]))["data"] == base64.b64encode(b"\1\2\3").decode()
    with pytest.raises(ConversionError, match="invalid base64"):
        json_to_message(Image, {"data": "not base64!"})
    # rosbridge and roslibjs clients may send the bytes as a list of ints
    listed = json_to_message(Image, {"data": [1, 2, 255]})
    assert listed.data == b"\1\2\xff"
    assert message_to_json(round_trip(listed))["data"] == base64.b64encode(b"\1\2\xff").decode()
    with pytest.raises(ConversionError, match=r"message\.data\[1\]: 256 is out of range"):
        json_to_message(Image, {"data": [1, 256]})
    with pytest.raises(ConversionError, match=r"message\.data\[0\]: expected an integer"):
        json_to_message(Image, {"data": [1.5]})
    with pytest.raises(ConversionError, match=r"expected base64 text or a JSON array of uint8"):
        json_to_message(Image, {"data": {"0": 1}})


def test_nested_messages_and_header():
    odometry = json_to_message(
        Odometry,
        {
            "header": {"seq": 7, "stamp": {"secs": 10, "nsecs": 5}, "frame_id": "robot1/odom"},
            "child_frame_id": "robot1/base_link",
            "pose": {"pose": {"position": {"x": 1.5, "y": -2, "z": 0}}, "covariance": [0.0] * 36},
        },
    )
    assert odometry.header.stamp == genpy.Time(10, 5)
    assert odometry.pose.pose.position == Point(1.5, -2.0, 0.0)
    assert odometry.pose.pose.orientation == Quaternion(0.0, 0.0, 0.0, 0.0)  # default kept
    as_json = message_to_json(round_trip(odometry))
    assert as_json["header"] == {
        "seq": 7,
        "stamp": {"secs": 10, "nsecs": 5},
        "frame_id": "robot1/odom",
    }
    with pytest.raises(
        ConversionError, match=r"message\.pose\.pose\.position\.x: expected a number"
    ):
        json_to_message(Odometry, {"pose": {"pose": {"position": {"x": "one"}}}})
    with pytest.raises(ConversionError, match=r"message\.pose: expected a JSON object"):
        json_to_message(Odometry, {"pose": [1, 2]})


def test_arrays_of_messages():
    transforms = {
        "transforms": [
            {"header": {"frame_id": "odom"}, "child_frame_id": "base_link"},
            {"transform": {"translation": {"x": 3.0}, "rotation": {"w": 1.0}}},
        ]
    }
    message = round_trip(json_to_message(TFMessage, transforms))
    assert isinstance(message.transforms[0], TransformStamped)
    assert message.transforms[1].transform.translation.x == 3.0
    assert message_to_json(message)["transforms"][0]["child_frame_id"] == "base_link"
    with pytest.raises(ConversionError, match=r"message\.transforms\[1\]\.transform: .* no field"):
        json_to_message(TFMessage, {"transforms": [{}, {"transform": {"scale": 2}}]})


def test_service_messages_and_constants():
    response = ListBagsResponse(
        success=True,
        message="1 bag(s)",
        bags=[BagInfo(bag_id="ab", size=2**40, start=genpy.Time(1, 2), topics=["/t"])],
    )
    as_json = message_to_json(round_trip(response))
    assert as_json["bags"][0]["size"] == 2**40
    assert as_json["bags"][0]["start"] == {"secs": 1, "nsecs": 2}
    status = round_trip(json_to_message(JobStatus, {"state": JobStatus.SUCCEEDED}))
    assert "SUCCEEDED" not in message_to_json(status)  # constants are not fields
    assert service_type("davinci/ListBags") is ListBags
    assert message_type("geometry_msgs/Pose") is Pose


def test_unknown_fields_and_types_are_named():
    with pytest.raises(ConversionError, match=r"std_msgs/String has no field\(s\) colour, size"):
        json_to_message(std.String, {"data": "x", "size": 1, "colour": 2})
    with pytest.raises(ConversionError, match="expected a JSON object for std_msgs/String"):
        json_to_message(std.String, "x")
    with pytest.raises(ConversionError, match="no such ROS message type"):
        message_type("nope_msgs/Nothing")
    with pytest.raises(ConversionError, match="no such ROS service type"):
        service_type("nope")


def test_binary_must_be_exactly_one_message():
    data = message_to_binary(std.String(data="building"))
    assert binary_to_message(std.String, data).data == "building"
    for wrong in (data[:-2], data + b"\0", b""):
        with pytest.raises(ConversionError, match="not a serialised std_msgs/String"):
            binary_to_message(std.String, wrong)
