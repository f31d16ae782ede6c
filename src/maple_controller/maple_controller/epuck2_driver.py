"""The e-puck2 driver's wire format (cyberbotics epuck_ros2), forward and inverse, in plain Python.

The driver runs on the Pi-puck and turns the e-puck2's raw sensor values into ROS messages
with its own tables, in single precision (docs/real-robots.md lists every constant):

- proximity: the reflected-light intensity goes through a piecewise-linear table to a
  distance in metres (`sensor_msgs/Range`);
- light: the raw ambient-light value travels unchanged as `sensor_msgs/Illuminance`;
- ground: the raw value goes through a two-point table, range = (1000 - raw) / 43750 m;
- wheels: a `Twist` becomes each wheel's rad/s through the wheel distance and radius, then
  rad/s / 0.0068 truncated to an integer motor speed, clipped at +-1108.

The forward functions reproduce the driver's single-precision arithmetic, one rounding per
operation, so that the lab emulator publishes what the driver publishes; the inverse
functions recover the raw integer the driver started from. Nothing here needs numpy.
"""

from __future__ import annotations

import math
import struct

DRIVER_QUEUE_DEPTH = 1
"""Every publisher and subscription of the driver keeps the last message (reliable, volatile)."""

NUM_PROXIMITY = 8
NUM_LIGHT = 8
NUM_GROUND = 3


def float32(value: float) -> float:
    """Return `value` rounded to the nearest single-precision float, as a C `float` holds it."""
    return struct.unpack('<f', struct.pack('<f', value))[0]


INFRARED_TABLE: tuple[tuple[float, float], ...] = tuple(
    (float32(distance), float32(intensity)) for distance, intensity in (
        (0.0, 4095.0), (0.005, 2133.33), (0.01, 1465.73), (0.015, 601.46),
        (0.02, 383.84), (0.03, 234.93), (0.04, 158.03), (0.05, 120.0)))
"""(distance m, intensity) pairs of the proximity table, intensity decreasing, as floats."""

GROUND_TABLE: tuple[tuple[float, float], ...] = ((0.0, 1000.0), (float32(0.016), 300.0))
"""(distance m, raw) pairs of the ground table: raw = 1000 - 43750 range."""

WHEEL_DISTANCE_M = float32(0.05685)
WHEEL_RADIUS_M = float32(0.02)
"""The driver's default `wheel_distance` and `wheel_radius` parameters (C floats)."""
MOTOR_STEP_RAD_S = 0.0068
"""One unit of the e-puck2's motor speed, in wheel rad/s."""
MAX_MOTOR_STEPS = 1108
"""The driver clips each wheel's motor speed to +-1108 units (0.1507 m/s at 0.02 m)."""

_SATURATED_RANGE_M = -0.5
"""A range below this comes from the driver's edge case: an intensity of exactly 4095 fails
every in-table test and is extrapolated along the table's last segment (to -0.995 m)."""


def _interpolate(value: float, start_x: float, start_y: float, end_x: float, end_y: float
                 ) -> float:
    """The driver's straight line through two table points, one float rounding per step."""
    slope = float32(float32(end_y - start_y) / float32(end_x - start_x))
    return float32(float32(slope * float32(value - start_x)) + start_y)


def _table_value(value: float, table: tuple[tuple[float, float], ...]) -> float:
    """The driver's table look-up: the segment holding `value`, else extrapolation."""
    for (y0, x0), (y1, x1) in zip(table, table[1:], strict=False):
        if x0 > value >= x1 or x0 < value <= x1:
            return _interpolate(value, x0, y0, x1, y1)
    (y0, x0), (y1, x1) = (table[0], table[1]) if value > table[0][1] else (table[-2], table[-1])
    return _interpolate(value, x0, y0, x1, y1)


def intensity_to_range(intensity: int) -> float:
    """Return the `range` (m) the driver publishes for a proximity intensity (0 .. 65535)."""
    return _table_value(float32(intensity), INFRARED_TABLE)


def _inverse_segment(range_m: float) -> tuple[tuple[float, float], tuple[float, float]]:
    """The table segment whose line the driver used to give `range_m`."""
    table = INFRARED_TABLE
    if range_m < _SATURATED_RANGE_M or range_m > table[-1][0]:
        return table[-2], table[-1]
    if range_m <= table[0][0]:
        return table[0], table[1]
    return next((a, b) for a, b in zip(table, table[1:], strict=False) if a[0] <= range_m <= b[0])


def _exact_integer(estimate: float, forward, target: float, low: int, high: int) -> int:  # noqa: ANN001
    """The integer near `estimate` whose forward image is `target`, else the nearest one."""
    nearest = min(max(round(estimate), low), high)
    for candidate in (nearest, nearest - 1, nearest + 1):
        if low <= candidate <= high and forward(candidate) == target:
            return candidate
    return nearest


def range_to_intensity(range_m: float) -> int:
    """Return the proximity intensity behind a `range` the driver published (0 .. 65535).

    Exact for every range the driver can publish; any other range gives the intensity of
    the table's straight line through it, rounded.
    """
    if not math.isfinite(range_m):
        raise ValueError(f'proximity range {range_m} is not a finite number')
    (d0, i0), (d1, i1) = _inverse_segment(range_m)
    estimate = i0 + (range_m - d0) * (i1 - i0) / (d1 - d0)
    return _exact_integer(estimate, intensity_to_range, range_m, 0, 65535)


def ground_raw_to_range(raw: int) -> float:
    """Return the `range` (m) the driver publishes on /gsN for a ground sensor's raw value."""
    return _table_value(float32(raw), GROUND_TABLE)


def ground_range_to_raw(range_m: float) -> int:
    """Return the ground sensor's raw value (int16) behind a /gsN `range`: 1000 - 43750 range."""
    if not math.isfinite(range_m):
        raise ValueError(f'ground range {range_m} is not a finite number')
    return _exact_integer(1000.0 - 43750.0 * range_m, ground_raw_to_range, range_m,
                          -32768, 32767)


def illuminance_to_light_raw(illuminance: float) -> int:
    """Return the raw ambient-light value an `Illuminance` message carries (not lux)."""
    if not math.isfinite(illuminance):
        raise ValueError(f'illuminance {illuminance} is not a finite number')
    return round(illuminance)


def wheel_speeds_to_twist(left_m_s: float, right_m_s: float,
                          wheel_distance_m: float = WHEEL_DISTANCE_M,
                          wheel_radius_m: float = WHEEL_RADIUS_M) -> tuple[float, float]:
    """Return the (linear.x, angular.z) of a Twist the driver turns into these wheel speeds.

    Each wheel gets its nearest motor speed n (within half a unit, 6.8e-5 m/s at 0.02 m);
    the Twist asks for n + 1/2 units away from zero, so the driver's truncation lands on n
    whatever the rounding of its arithmetic.
    """
    targets = []
    for speed in (left_m_s, right_m_s):
        if not math.isfinite(speed):
            raise ValueError(f'wheel speed {speed} is not a finite number')
        steps = round(speed / (MOTOR_STEP_RAD_S * wheel_radius_m))
        steps = min(max(steps, -MAX_MOTOR_STEPS), MAX_MOTOR_STEPS)
        targets.append(0.0 if steps == 0 else (steps + math.copysign(0.5, steps))
                       * MOTOR_STEP_RAD_S)
    left_rad_s, right_rad_s = targets
    linear = wheel_radius_m * (left_rad_s + right_rad_s) / 2.0
    angular = wheel_radius_m * (right_rad_s - left_rad_s) / wheel_distance_m
    return linear, angular
