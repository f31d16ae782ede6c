from __future__ import annotations

import math

from hypothesis import given
from hypothesis import strategies as st
import numpy as np
import pytest

from maple_controller.polar import (
    from_polar,
    to_polar,
    unit_vectors,
    vector_sum,
    wheel_pair_from_vector,
    wrap_unsigned_from_atan2,
)
from oracles.polar import wrap_signed, wrap_unsigned

BT_COS_FLOOR = -0.5
finite = st.floats(-10.0, 10.0, allow_nan=False)


def test_wrap_signed_keeps_the_closed_interval_and_wraps_the_rest():
    angles = np.array([-math.pi, math.pi, 0.5, 1.5 * math.pi, -1.5 * math.pi])
    expected = np.array([-math.pi, math.pi, 0.5, -0.5 * math.pi, 0.5 * math.pi])
    np.testing.assert_allclose(wrap_signed(angles), expected, atol=1e-15)


def test_wrap_unsigned_maps_negative_angles_above_pi():
    angles = np.array([0.0, 2 * math.pi, -0.5 * math.pi, 2.5 * math.pi])
    expected = np.array([0.0, 2 * math.pi, 1.5 * math.pi, 0.5 * math.pi])
    np.testing.assert_allclose(wrap_unsigned(angles), expected, atol=1e-15)


def test_polar_round_trip_and_zero_vector_has_angle_zero():
    x, y = from_polar(2.0, math.pi / 3)
    length, angle = to_polar(x, y)
    assert length == pytest.approx(2.0) and angle == pytest.approx(math.pi / 3)
    assert to_polar(0.0, 0.0) == (0.0, 0.0)


@given(st.floats(-math.pi, math.pi) | st.sampled_from([-math.pi, -0.0, 0.0, math.pi, math.nan]))
def test_wrap_of_atan2_angles_equals_the_general_wrap_bit_for_bit(angle):
    got = wrap_unsigned_from_atan2(np.array([angle]))
    assert got.tobytes() == wrap_unsigned(np.array([angle])).tobytes()


def test_vector_sum_adds_readings_over_the_last_axis():
    values = np.array([[1.0, 1.0, 0.0]])
    angles = np.array([0.0, math.pi / 2, math.pi])
    x, y = vector_sum(values, unit_vectors(angles))
    np.testing.assert_allclose([x[0], y[0]], [1.0, 1.0])


def wheel_speeds_from_vector(x, y, cos_floor=None):
    """The (..., 2) [left, right] wheel speeds of `wheel_pair_from_vector`."""
    return np.stack(wheel_pair_from_vector(x, y, cos_floor), axis=-1)


# Facts a.0 worked cases: (vector angle in degrees, automode wheels, bt-2018 wheels) in m/s.
WHEEL_CASES = [
    (0.0, (0.12, 0.12), (0.12, 0.12)),            # theta = 0 is not "on the left"
    (90.0, (0.0, 0.12), (0.0, 0.12)),             # left = cos 90 = 0, right = 1
    (60.0, (0.06, 0.12), (0.06, 0.12)),
    (-60.0, (0.12, 0.06), (0.12, 0.06)),          # theta = 300: left = 1, right = cos
    (135.0, (-0.12 * math.sqrt(0.5), 0.12), (-0.06, 0.12)),  # cos floored at -0.5
    (180.0, (0.12, -0.12), (0.12, -0.06)),        # theta = pi is not "on the left"
    (-135.0, (0.12, -0.12 * math.sqrt(0.5)), (0.12, -0.06)),
]


@pytest.mark.parametrize(('degrees', 'automode', 'bt_2018'), WHEEL_CASES)
def test_vector_to_wheels_matches_the_reference_rule_in_both_profiles(degrees, automode, bt_2018):
    x, y = from_polar(3.0, math.radians(degrees))
    np.testing.assert_allclose(wheel_speeds_from_vector(x, y), automode, atol=1e-15)
    np.testing.assert_allclose(
        wheel_speeds_from_vector(x, y, BT_COS_FLOOR), bt_2018, atol=1e-15)


def test_vector_to_wheels_of_the_zero_vector_is_zero_not_nan():
    np.testing.assert_array_equal(wheel_speeds_from_vector(0.0, 0.0), [0.0, 0.0])


def test_vector_to_wheels_is_batched_over_any_leading_shape():
    x = np.ones((2, 3))
    assert wheel_speeds_from_vector(x, x).shape == (2, 3, 2)


@given(finite, finite, st.sampled_from([None, BT_COS_FLOOR]))
def test_the_faster_wheel_always_runs_at_full_speed(x, y, cos_floor):
    wheels = wheel_speeds_from_vector(x, y, cos_floor)
    if math.hypot(x, y) < 1e-100:  # x*x + y*y underflows to 0 (in the reference too)
        return
    assert np.max(np.abs(wheels)) == pytest.approx(0.12, abs=1e-15)
    assert np.min(wheels) >= (-0.12 if cos_floor is None else -0.06) - 1e-15


@given(finite, st.floats(1e-3, 10.0))
def test_mirroring_the_vector_swaps_the_wheels(x, y):
    left_turn = wheel_speeds_from_vector(x, y)
    right_turn = wheel_speeds_from_vector(x, -y)
    np.testing.assert_allclose(left_turn, right_turn[::-1], atol=1e-12)


def test_vector_to_wheels_of_the_zero_vector_raises_no_warning():
    with np.errstate(all='raise'):
        np.testing.assert_array_equal(wheel_speeds_from_vector([0.0, 1.0], [0.0, 0.0]),
                                      [[0.0, 0.0], [0.12, 0.12]])
