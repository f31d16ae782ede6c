"""The RM1.1 reference model of the e-puck as data: what a robot senses and how it acts.

docs/reference-model.md, "RM1.1", and the paper's Table 1. Readings are raw RM1.1 values,
batched over (episodes, robots); turning them into module inputs (vector sums, binary light, ground
majority) is the controller's job, not this module's.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np
from numpy.typing import NDArray

from maple_controller.validation import (
    BoolArray,
    check_range,
    FloatArray,
    frozen_array,
    identical,
    ReadingsError,
)

CONTROL_PERIOD_S = 0.1
"""One control step of the robot (10 Hz)."""

NUM_PROXIMITY = 8
NUM_LIGHT = 8
NUM_GROUND = 3

# The reference controller's label angles, written as it writes them (pi / divisor).
_LABEL_ANGLE_DIVISORS = (10.5884, 3.5999, 2.0, 1.2, 0.8571, 0.6667, 0.5806, 0.5247)
LABEL_ANGLES_RAD: tuple[float, ...] = tuple(math.pi / d for d in _LABEL_ANGLE_DIVISORS)
"""Angles (rad, robot frame, counter-clockwise from the heading) of the 8 proximity and light
readings: 17, 50, 90, 150, 210, 270, 310 and 343.1 degrees."""

SENSOR_RING_RADIUS_M = 0.036
"""Radius of the ring that carries the proximity and light sensors."""

GROUND_SENSOR_OFFSETS_M: tuple[tuple[float, float], ...] = (
    (0.03, -0.009), (0.03, 0.0), (0.03, 0.009),
)
"""Robot-frame (x forward, y left) positions of the 3 ground sensors."""

RAB_MAX_RANGE_M = 0.7
"""Range-and-bearing communication range (centre to centre)."""

RAB_RANGE_OFFSET_CM = 7.0
"""The reported range is 100 * centre distance - 7 cm (two body radii)."""

RAB_RANGE_BOUNDS_CM = (-RAB_RANGE_OFFSET_CM, 100.0 * RAB_MAX_RANGE_M - RAB_RANGE_OFFSET_CM)
"""Every reported range lies in this interval (a centre distance in [0, 0.7] m)."""

MAX_WHEEL_SPEED_M_S = 0.12
AXLE_LENGTH_M = 0.053
"""Distance between the two wheels of the differential drive."""

_WHEEL_SPEED_TOLERANCE_M_S = 1e-12  # rounding of (linear, angular) <-> (left, right)
_MAX_DERIVED_WHEEL_SPEED_M_S = MAX_WHEEL_SPEED_M_S + _WHEEL_SPEED_TOLERANCE_M_S


@dataclass(frozen=True, eq=False)
class SensorReadings:
    """What every robot of every episode senses in one control step (raw RM1.1).

    Range-and-bearing messages are indexed by sender: `rab_received[b, i, j]` says robot i of
    episode b received a message from robot j this step, with `rab_range_cm[b, i, j]` and
    `rab_bearing_rad[b, i, j]`; entries without a message are 0. The sender axis has the swarm
    size S, so a single robot's readings (as in a controller node) are shaped (1, 1, S).

    Attributes:
        proximity: (B, N, 8) float64 in [0, 1], at `LABEL_ANGLES_RAD`.
        light: (B, N, 8) float64 in [0, 1], at `LABEL_ANGLES_RAD`.
        ground: (B, N, 3) float64 in [0, 1] (black 0, gray 0.498, white 1).
        rab_received: (B, N, S) bool.
        rab_range_cm: (B, N, S) float64 in `RAB_RANGE_BOUNDS_CM`.
        rab_bearing_rad: (B, N, S) float64 in [-pi, pi], receiver frame.

    Raises:
        ReadingsError: on a wrong shape or type, a value out of range, or a range or bearing
            where no message was received, naming the field and index.
    """

    proximity: FloatArray
    light: FloatArray
    ground: FloatArray
    rab_received: BoolArray
    rab_range_cm: FloatArray
    rab_bearing_rad: FloatArray

    @property
    def num_episodes(self) -> int:
        """B, the number of episodes in the batch."""
        return int(self.proximity.shape[0])

    @property
    def num_robots(self) -> int:
        """N, the number of robots per episode in this batch value."""
        return int(self.proximity.shape[1])

    @property
    def num_senders(self) -> int:
        """S, the swarm size that range-and-bearing messages are indexed by."""
        return int(self.rab_received.shape[2])

    def __post_init__(self) -> None:
        """Validate and freeze every array."""
        shape = np.shape(self.proximity)
        if len(shape) != 3:
            raise ReadingsError(f'proximity: expected shape (B, N, 8), got {shape}')
        batch = shape[:2]
        senders = np.shape(self.rab_received)[-1:] or (0,)
        layout = {
            'proximity': (np.float64, (*batch, NUM_PROXIMITY)),
            'light': (np.float64, (*batch, NUM_LIGHT)),
            'ground': (np.float64, (*batch, NUM_GROUND)),
            'rab_received': (np.bool_, (*batch, *senders)),
            'rab_range_cm': (np.float64, (*batch, *senders)),
            'rab_bearing_rad': (np.float64, (*batch, *senders)),
        }
        for field, (dtype, field_shape) in layout.items():
            object.__setattr__(
                self, field, frozen_array(field, getattr(self, field), dtype, field_shape))
        self._check_values()

    def _check_values(self) -> None:
        for field in ('proximity', 'light', 'ground'):
            check_range(field, getattr(self, field), 0.0, 1.0)
        check_range('rab_range_cm', self.rab_range_cm, *RAB_RANGE_BOUNDS_CM)
        check_range('rab_bearing_rad', self.rab_bearing_rad, -math.pi, math.pi)
        for field in ('rab_range_cm', 'rab_bearing_rad'):
            stray = (getattr(self, field) != 0.0) & ~self.rab_received
            if stray.any():
                index = ', '.join(str(int(i)) for i in np.argwhere(stray)[0])
                raise ReadingsError(f'{field}[{index}] is set but no message was received')

    def of_episodes(self, episodes: NDArray[np.int64]) -> SensorReadings:
        """Return the readings of some episodes of the batch, in the order of `episodes`.

        Args:
            episodes: (K,) int64 episode indices.
        """
        subset = object.__new__(SensorReadings)  # a part of valid readings is valid: no checks
        for field in READINGS_FIELDS:
            array = np.take(getattr(self, field), episodes, axis=0)
            array.setflags(write=False)
            object.__setattr__(subset, field, array)
        return subset

    def identical_to(self, other: SensorReadings) -> bool:
        """Return True when both hold the same values bit for bit (NaN-free by construction)."""
        return all(
            identical(getattr(self, field), getattr(other, field))
            for field in READINGS_FIELDS
        )


READINGS_FIELDS = (
    'proximity', 'light', 'ground', 'rab_received', 'rab_range_cm', 'rab_bearing_rad',
)


@dataclass(frozen=True, eq=False)
class WheelCommand:
    """The wheel command of every robot of every episode, as body velocities.

    Stored as (linear, angular) velocity, the fields of the `cmd_vel` message, so that a
    command crosses DDS bit for bit; the two wheel speeds are derived from it by one function
    (`wheel_speeds`) on every path.

    Attributes:
        linear_m_s: (B, N) float64, forward speed of the axle centre.
        angular_rad_s: (B, N) float64, counter-clockwise turn rate.

    Raises:
        ReadingsError: on a shape mismatch or a derived wheel speed beyond +-0.12 m/s.
    """

    linear_m_s: FloatArray
    angular_rad_s: FloatArray

    def __post_init__(self) -> None:
        """Validate and freeze both arrays."""
        shape = np.shape(self.linear_m_s)
        if len(shape) != 2:
            raise ReadingsError(f'linear_m_s: expected shape (B, N), got {shape}')
        for field in ('linear_m_s', 'angular_rad_s'):
            object.__setattr__(
                self, field, frozen_array(field, getattr(self, field), np.float64, shape))
        speeds = self.wheel_speeds()
        if speeds.size and np.abs(speeds).max() <= _MAX_DERIVED_WHEEL_SPEED_M_S:
            return  # the common case, in one reduction (False for NaN)
        check_range('wheel_speeds', speeds, -MAX_WHEEL_SPEED_M_S, MAX_WHEEL_SPEED_M_S,
                    tolerance=_WHEEL_SPEED_TOLERANCE_M_S)

    @classmethod
    def from_wheel_speeds(cls, wheel_speeds_m_s: FloatArray) -> WheelCommand:
        """Build a command from (B, N, 2) float64 [left, right] wheel speeds in m/s."""
        speeds = np.asarray(wheel_speeds_m_s, dtype=np.float64)
        if speeds.ndim != 3 or speeds.shape[2] != 2:
            raise ReadingsError(f'wheel_speeds: expected shape (B, N, 2), got {speeds.shape}')
        left, right = speeds[..., 0], speeds[..., 1]
        return cls(linear_m_s=(left + right) / 2.0, angular_rad_s=(right - left) / AXLE_LENGTH_M)

    def wheel_speeds(self) -> FloatArray:
        """Return (B, N, 2) float64 [left, right] wheel speeds in m/s."""
        half_difference = self.angular_rad_s * (AXLE_LENGTH_M / 2.0)
        return np.stack(
            [self.linear_m_s - half_difference, self.linear_m_s + half_difference], axis=-1)

    def identical_to(self, other: WheelCommand) -> bool:
        """Return True when both hold the same values bit for bit."""
        return (identical(self.linear_m_s, other.linear_m_s)
                and identical(self.angular_rad_s, other.angular_rad_s))
