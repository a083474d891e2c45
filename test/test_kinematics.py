"""Tests of fuzzy_apf_nav.basics.kinematics against closed forms."""

import math

from hypothesis import given, strategies as st
import numpy as np
import pytest

from fuzzy_apf_nav.basics.kinematics import (body_to_wheels, quaternion_from_yaw,
                                             range_readings_to_points, range_to_point,
                                             wheels_to_body, wrap_angle, yaw_from_quaternion)

angle = st.floats(-1e3, 1e3, allow_nan=False)


@pytest.mark.parametrize('raw, wrapped', [
    (0.0, 0.0), (math.pi, math.pi), (-math.pi, math.pi), (3 * math.pi, math.pi),
    (-3 * math.pi, math.pi), (2 * math.pi, 0.0), (1.5 * math.pi, -0.5 * math.pi),
    (-1.5 * math.pi, 0.5 * math.pi), (7.0, 7.0 - 2 * math.pi), (-7.0, 2 * math.pi - 7.0)])
def test_wrap_angle_known_values(raw, wrapped):
    """Hand-picked angles, including both ends of the interval."""
    assert wrap_angle(raw) == pytest.approx(wrapped, abs=1e-12)
    assert wrap_angle(np.array([raw]))[0] == pytest.approx(wrapped, abs=1e-12)


@given(angle)
def test_wrap_angle_range_and_equivalence(a):
    """The result is in (-pi, pi] and differs from the input by a multiple of 2 pi."""
    w = wrap_angle(a)
    assert -math.pi < w <= math.pi
    turns = (a - w) / (2 * math.pi)
    assert turns == pytest.approx(round(turns), abs=1e-9)
    assert wrap_angle(np.array([a, a]))[1] == pytest.approx(w, abs=1e-12)


def test_wrap_angle_keeps_in_range_values_exactly():
    """Values already in range come back bit for bit."""
    for a in (1e-20, -1e-20, 0.1, -3.0, math.pi):
        assert wrap_angle(a) == a


@given(st.floats(-math.pi, math.pi))
def test_quaternion_round_trip(yaw):
    """quaternion_from_yaw is a unit quaternion whose yaw is the input."""
    x, y, z, w = quaternion_from_yaw(yaw)
    assert (x, y) == (0.0, 0.0)
    assert x * x + y * y + z * z + w * w == pytest.approx(1.0)
    assert yaw_from_quaternion(x, y, z, w) == pytest.approx(wrap_angle(yaw), abs=1e-12)


def test_yaw_from_a_rolled_quaternion():
    """A roll of pi/2 followed by a yaw of 0.5: yaw extraction ignores the roll."""
    roll, yaw = math.pi / 2, 0.5
    # q = q_yaw * q_roll (z-y-x convention).
    cr, sr, cy, sy = math.cos(roll / 2), math.sin(roll / 2), math.cos(yaw / 2), math.sin(yaw / 2)
    x, y, z, w = cy * sr, sy * sr, sy * cr, cy * cr
    assert yaw_from_quaternion(x, y, z, w) == pytest.approx(yaw)


def test_wheels_hand_values():
    """Hand values: v = 0.5, omega = 1, r = 0.05, L = 0.3 give w_l = 7, w_r = 13 rad/s."""
    w_left, w_right = body_to_wheels(0.5, 1.0, 0.05, 0.3)
    assert (w_left, w_right) == (pytest.approx(7.0), pytest.approx(13.0))
    assert wheels_to_body(7.0, 13.0, 0.05, 0.3) == (pytest.approx(0.5), pytest.approx(1.0))
    assert wheels_to_body(24.0, 24.0, 0.05, 0.3) == (pytest.approx(1.2), 0.0)


@given(st.floats(-2, 2), st.floats(-5, 5))
def test_wheel_round_trip(v, omega):
    """wheels_to_body inverts body_to_wheels."""
    v2, omega2 = wheels_to_body(*body_to_wheels(v, omega, 0.05, 0.3), 0.05, 0.3)
    assert v2 == pytest.approx(v, abs=1e-12) and omega2 == pytest.approx(omega, abs=1e-12)


def test_range_to_point_hand_values():
    """Left sensor (pi/3) of a robot at (1, 2) facing +y, 0.5 m reading, radius 0.2."""
    x, y = range_to_point((1.0, 2.0, math.pi / 2), math.pi / 3, 0.2, 0.5)
    bearing = math.pi / 2 + math.pi / 3
    assert x == pytest.approx(1.0 + 0.7 * math.cos(bearing))
    assert y == pytest.approx(2.0 + 0.7 * math.sin(bearing))
    assert range_to_point((0.0, 0.0, 0.0), 0.0, 0.2, 1.0) == (pytest.approx(1.2), 0.0)
    with pytest.raises(ValueError):
        range_to_point((0.0, 0.0, 0.0), 0.0, 0.2, math.inf)


def test_range_readings_follow_rep117():
    """+inf and nan give no point, -inf gives a point at the rim."""
    pose = (0.0, 0.0, 0.0)
    points = range_readings_to_points(
        pose, [(0.0, math.inf), (math.pi / 3, math.nan), (-math.pi / 3, -math.inf),
               (0.0, 1.0)], 0.2)
    assert points.shape == (2, 2)
    np.testing.assert_allclose(points[0], [0.2 * math.cos(-math.pi / 3),
                                           0.2 * math.sin(-math.pi / 3)])
    np.testing.assert_allclose(points[1], [1.2, 0.0])
    assert range_readings_to_points(pose, [], 0.2).shape == (0, 2)
