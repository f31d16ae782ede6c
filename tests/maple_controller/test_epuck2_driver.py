"""The e-puck2 driver's wire format: its constants, tables and wheel inverse, both ways."""

from __future__ import annotations

import math

from hypothesis import given
from hypothesis import strategies as st
import pytest

from maple_controller import epuck2_driver as driver
from maple_controller.reference_model import MAX_WHEEL_SPEED_M_S
from support import epuck2_driver_model as model

MOTOR_STEP_M_S = driver.MOTOR_STEP_RAD_S * driver.WHEEL_RADIUS_M


def test_the_tables_and_constants_are_the_drivers():
    assert [(round(d, 6), round(i, 2)) for d, i in driver.INFRARED_TABLE] == [
        (0.0, 4095.0), (0.005, 2133.33), (0.01, 1465.73), (0.015, 601.46), (0.02, 383.84),
        (0.03, 234.93), (0.04, 158.03), (0.05, 120.0)]
    assert model.DRIVER_PERIOD_S == 0.064 and driver.MAX_MOTOR_STEPS == 1108
    assert driver.WHEEL_DISTANCE_M == pytest.approx(0.05685, abs=1e-8)
    assert driver.WHEEL_RADIUS_M == pytest.approx(0.02, abs=1e-9)
    assert [round(math.degrees(a)) for a in model.PROXIMITY_ANGLES_RAD] == [
        -15, -45, -90, -150, 150, 90, 45, 15]
    assert MOTOR_STEP_M_S == pytest.approx(1.36e-4, rel=1e-6)


@pytest.mark.parametrize('intensity, distance', [
    (2133, 0.005), (1466, 0.01), (601, 0.015), (384, 0.02), (235, 0.03), (158, 0.04),
    (120, 0.05)])
def test_a_table_point_gives_its_distance(intensity, distance):
    assert driver.intensity_to_range(intensity) == pytest.approx(distance, abs=2e-5)


def test_ranges_fall_as_intensity_rises_and_extrapolate_beyond_the_table():
    ranges = [driver.intensity_to_range(i) for i in range(4095)]
    assert all(a >= b for a, b in zip(ranges, ranges[1:], strict=False))
    assert driver.intensity_to_range(0) == pytest.approx(0.05 + 120 * 0.01 / 38.03, rel=1e-4)
    # 4095 itself fails the driver's in-table tests and takes the last segment's line
    assert driver.intensity_to_range(4095) == pytest.approx(-0.9953, abs=1e-3)
    assert -0.2 < driver.intensity_to_range(65535) < 0.0


def test_every_intensity_the_driver_can_publish_comes_back_exactly():
    wrong = [i for i in list(range(0, 5000)) + list(range(5000, 65536, 97))
             if driver.range_to_intensity(driver.intensity_to_range(i)) != i]
    assert not wrong


def test_every_range_the_driver_publishes_is_a_c_float():
    for intensity in range(0, 4200, 7):
        value = driver.intensity_to_range(intensity)
        assert driver.float32(value) == value


def table_intensity(range_m):
    """The table's straight line through a range in [0, 0.05] m, independently of the driver."""
    table = driver.INFRARED_TABLE
    for (d0, i0), (d1, i1) in zip(table, table[1:], strict=False):
        if d0 <= range_m <= d1:
            return i0 + (range_m - d0) / (d1 - d0) * (i1 - i0)
    raise AssertionError(range_m)


@given(st.floats(0.0, 0.05))
def test_a_range_between_driver_values_gives_the_tables_intensity(range_m):
    assert abs(driver.range_to_intensity(range_m) - table_intensity(range_m)) <= 0.5 + 1e-9


def test_ground_range_is_1000_minus_43750_range_and_comes_back_exactly():
    assert driver.ground_raw_to_range(1000) == 0.0
    assert driver.ground_raw_to_range(300) == pytest.approx(0.016, abs=1e-9)
    assert driver.ground_raw_to_range(650) == pytest.approx(350 / 43750, rel=1e-6)
    wrong = [raw for raw in range(-32768, 32768, 3)
             if driver.ground_range_to_raw(driver.ground_raw_to_range(raw)) != raw]
    assert not wrong


def test_illuminance_carries_the_raw_value():
    assert driver.illuminance_to_light_raw(3815.0) == 3815
    with pytest.raises(ValueError, match='illuminance nan is not a finite number'):
        driver.illuminance_to_light_raw(math.nan)


def test_the_drivers_inverse_truncates_towards_zero_and_clips():
    step = driver.MOTOR_STEP_RAD_S * driver.WHEEL_RADIUS_M
    assert model.motor_steps(10.7 * step, 0.0) == (10, 10)
    assert model.motor_steps(-10.7 * step, 0.0) == (-10, -10)
    assert model.motor_steps(1.0, 0.0) == (1108, 1108)
    # turning in place: angular z = (right - left) / wheel distance
    left, right = model.motor_steps(0.0, 2 * 50 * step / driver.WHEEL_DISTANCE_M)
    assert (left, right) in ((-50, 50), (-49, 49))


wheel_speeds = st.floats(-MAX_WHEEL_SPEED_M_S, MAX_WHEEL_SPEED_M_S)


@given(wheel_speeds, wheel_speeds)
def test_a_twist_makes_the_driver_run_each_wheel_within_half_a_motor_step(left, right):
    linear, angular = driver.wheel_speeds_to_twist(left, right)
    steps = model.motor_steps(linear, angular)
    for wanted, got in zip((left, right), steps, strict=True):
        assert abs(model.steps_to_wheel_speed(got) - wanted) <= MOTOR_STEP_M_S / 2 + 1e-12
        assert got == round(wanted / MOTOR_STEP_M_S)


@given(st.integers(-882, 882), st.integers(-882, 882))
def test_a_wheel_speed_on_a_motor_step_is_kept_exactly(left, right):
    linear, angular = driver.wheel_speeds_to_twist(
        model.steps_to_wheel_speed(left), model.steps_to_wheel_speed(right))
    assert model.motor_steps(linear, angular) == (left, right)


def test_rm11s_top_speed_is_within_the_drivers_clip():
    linear, angular = driver.wheel_speeds_to_twist(MAX_WHEEL_SPEED_M_S, -MAX_WHEEL_SPEED_M_S)
    assert model.motor_steps(linear, angular) == (882, -882)


def test_a_lab_with_other_wheels_passes_its_own_geometry():
    linear, angular = driver.wheel_speeds_to_twist(0.05, 0.1, 0.053, 0.0205)
    left, right = model.motor_steps(linear, angular, 0.053, 0.0205)
    assert abs(model.steps_to_wheel_speed(left, 0.0205) - 0.05) <= 0.0068 * 0.0205 / 2
    assert abs(model.steps_to_wheel_speed(right, 0.0205) - 0.1) <= 0.0068 * 0.0205 / 2
