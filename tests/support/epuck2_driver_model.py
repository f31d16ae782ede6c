"""What the e-puck2's own driver does, for the stand-in drivers of the tests.

The product reads the driver's messages (`maple_controller.epuck2_driver`); these are the
driver's side of the wire: its publishing period, its sensors' geometry and Range limits, the
integer motor speeds it sets for a `cmd_vel`, and the raw values a calibrated robot reads for
given RM1.1 readings. A lab emulator would move them into the product.
"""

from __future__ import annotations

from collections.abc import Sequence
import math

from maple_controller.calibration import Calibration, LIGHT_FULL_SCALE
from maple_controller.epuck2_driver import (
    float32,
    MAX_MOTOR_STEPS,
    MOTOR_STEP_RAD_S,
    WHEEL_DISTANCE_M,
    WHEEL_RADIUS_M,
)

DRIVER_PERIOD_S = 0.064
"""The driver's one timer: every topic is published every 64 ms."""

PROXIMITY_ANGLES_RAD: tuple[float, ...] = tuple(
    math.radians(degrees) for degrees in (-15, -45, -90, -150, 150, 90, 45, 15))
"""Heading of sensors ps0 .. ps7 in the robot frame (counter-clockwise from the front)."""

RANGE_FIELD_OF_VIEW_RAD = float32(15 * math.pi / 180)
PROXIMITY_MIN_RANGE_M = float32(0.045)
PROXIMITY_MAX_RANGE_M = float32(0.025)
"""The driver's Range limits of ps0 .. ps7 as it sets them (its minimum exceeds its maximum)."""
GROUND_MIN_RANGE_M = 0.0
GROUND_MAX_RANGE_M = float32(0.016)


def motor_steps(linear_m_s: float, angular_rad_s: float,
                wheel_distance_m: float = WHEEL_DISTANCE_M,
                wheel_radius_m: float = WHEEL_RADIUS_M) -> tuple[int, int]:
    """Return the (left, right) motor speeds the driver sets for a `cmd_vel` Twist.

    Each wheel's rad/s is (2 linear -+ angular distance) / (2 radius), divided by 0.0068,
    clipped to +-1108 and truncated towards zero, as the driver's C++ does.
    """
    left = (2.0 * linear_m_s - angular_rad_s * wheel_distance_m) / (2.0 * wheel_radius_m)
    right = (2.0 * linear_m_s + angular_rad_s * wheel_distance_m) / (2.0 * wheel_radius_m)
    return tuple(int(min(max(v / MOTOR_STEP_RAD_S, -MAX_MOTOR_STEPS), MAX_MOTOR_STEPS))
                 for v in (left, right))


def steps_to_wheel_speed(steps: int, wheel_radius_m: float = WHEEL_RADIUS_M) -> float:
    """Return the wheel's rim speed (m/s) of a motor speed, for a wheel of `wheel_radius_m`."""
    return steps * MOTOR_STEP_RAD_S * wheel_radius_m


def denormalise(reading: float, low: float, high: float) -> int:
    """Return the raw integer whose normalised value is nearest `reading` (in [0, 1])."""
    return round(low + reading * (high - low))


def proximity_intensities(calibration: Calibration, readings: Sequence[float]) -> list[int]:
    """Return the intensities a calibrated robot reads for 8 RM1.1 proximity readings."""
    return [denormalise(r, low, high) for r, low, high in
            zip(readings, calibration.proximity_min, calibration.proximity_max, strict=True)]


def light_raws(calibration: Calibration, readings: Sequence[float]) -> list[int]:
    """Return the raw light values a calibrated robot reads for 8 RM1.1 light readings."""
    return [round(LIGHT_FULL_SCALE - (base + r * (LIGHT_FULL_SCALE - base)))
            for r, base in zip(readings, calibration.light_base, strict=True)]


def ground_raws(calibration: Calibration, readings: Sequence[float]) -> list[int]:
    """Return the raw ground values a calibrated robot reads for 3 RM1.1 ground readings."""
    return [denormalise(r, black, white) for r, black, white in
            zip(readings, calibration.ground_black, calibration.ground_white, strict=True)]
