"""Server parameters from launch args (strings) or YAML (lists): the numbers, or a clear error."""

import pytest

from davinci.ros.params import float_list, named_floats


@pytest.mark.parametrize(
    "value",
    ["0.02 0.005 0.005 0.02", "0.02, 0.005, 0.005, 0.02", [0.02, 0.005, 0.005, 0.02]],
)
def test_four_numbers_from_a_launch_arg_or_a_yaml_list(value):
    assert float_list(value, 4, "odometry_noise") == (0.02, 0.005, 0.005, 0.02)


def test_a_lone_number_roslaunch_already_made_a_float():
    assert float_list(0.5, 1, "gain") == (0.5,)


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("0.01 0.01", "~odometry_noise: expected 4 numbers, got 2 in '0.01 0.01'"),
        ("0.01 a 0.01 0.01", "~odometry_noise: expected 4 numbers, got '0.01 a 0.01 0.01'"),
    ],
)
def test_a_wrong_list_names_the_parameter(value, message):
    with pytest.raises(ValueError) as caught:
        float_list(value, 4, "odometry_noise")
    assert str(caught.value) == message


@pytest.mark.parametrize(
    "value",
    ["roomba1:0.17,rovio1:0.15", "roomba1:0.17 rovio1:0.15", {"roomba1": 0.17, "rovio1": 0.15}],
)
def test_per_robot_radii_from_a_launch_arg_or_a_yaml_mapping(value):
    assert named_floats(value, "robot_radii") == {"roomba1": 0.17, "rovio1": 0.15}
    assert named_floats("", "robot_radii") == {}


@pytest.mark.parametrize("value", ["roomba1=0.17", "roomba1:wide", ":0.2"])
def test_bad_radii_name_the_parameter(value):
    with pytest.raises(ValueError, match=r"~robot_radii: expected NAME:NUMBER"):
        named_floats(value, "robot_radii")
