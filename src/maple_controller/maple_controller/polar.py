"""Robot-frame vector maths: sums of (value, angle) readings, angle wrapping, vector to wheels.

Angles are in radians, counter-clockwise from the robot's heading, as in ARGoS. Every function
is elementwise over any leading shape (a batch is (B, N)), so a robot's result never depends
on the batch it is computed in.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from maple_controller.reference_model import MAX_WHEEL_SPEED_M_S
from maple_controller.summation import numpy_order_sum
from maple_controller.validation import FloatArray

TWO_PI = 2.0 * math.pi


def wrap_unsigned_from_atan2(angle_rad: FloatArray) -> FloatArray:
    """Wrap atan2's angles, in [-pi, pi], into [0, 2 pi] as ARGoS' `UnsignedNormalize` does.

    There the normalisation moves only the negative angles, each by one addition of 2 pi
    (numpy's mod of a in [-pi, 0) by 2 pi is exactly a + 2 pi): fewer operations.

    Args:
        angle_rad: (...) float64 angles in [-pi, pi] (or NaN), radians.

    Returns:
        (...) float64 angles in [0, 2 pi], radians.
    """
    return np.where(angle_rad < 0.0, angle_rad + TWO_PI, angle_rad)


def from_polar(length: ArrayLike, angle_rad: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Return the Cartesian components of vectors given by length and angle.

    Args:
        length: (...) float64 vector lengths (any unit).
        angle_rad: (...) float64 directions, radians.

    Returns:
        (x, y): two (...) float64 arrays, in the unit of `length`.
    """
    length = np.asarray(length, dtype=np.float64)
    angle = np.asarray(angle_rad, dtype=np.float64)
    return length * np.cos(angle), length * np.sin(angle)


def to_polar(x: ArrayLike, y: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Return the length and the angle (atan2, in [-pi, pi]) of vectors.

    The zero vector has angle 0, as ARGoS' `CVector2::Angle` gives.

    Args:
        x: (...) float64 forward components.
        y: (...) float64 leftward components.

    Returns:
        (length, angle_rad): two (...) float64 arrays.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    return np.sqrt(x * x + y * y), np.arctan2(y, x)


def unit_vectors(angles_rad: ArrayLike) -> FloatArray:
    """Return the unit vectors of directions, as `vector_sum` takes them.

    Args:
        angles_rad: (K,) float64 directions, radians.

    Returns:
        (K, 2) float64 [cos, sin] of each direction.
    """
    angles = np.asarray(angles_rad, dtype=np.float64)
    return np.stack([np.cos(angles), np.sin(angles)], axis=-1)


def vector_sum(values: ArrayLike, units: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Add up readings as vectors (value, angle) over their last axis.

    The components are those of `from_polar` (value times the direction's cosine and
    sine), added in numpy's order of a `sum` over the last axis (`numpy_order_sum`), whole
    reading slices at a time.

    Args:
        values: (..., K) float64 reading values (for example (B, N, 8) proximity).
        units: (K, 2) float64 `unit_vectors` of the readings' directions.

    Returns:
        (x, y): two (...) float64 arrays, the components of the sum.
    """
    values = np.asarray(values, dtype=np.float64)
    # (K, 2, 1, ...) unit vectors times (K, 1, ...) readings: (K, 2, ...) reading-major.
    directions = units.reshape((-1, 2) + (1,) * (values.ndim - 1))
    readings = values.transpose((values.ndim - 1, *range(values.ndim - 1)))[:, None]
    x, y = numpy_order_sum(np.multiply(readings, directions, order='C'), 0)
    return x, y


def wheel_pair_from_vector(
    x: ArrayLike, y: ArrayLike, cos_floor: float | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Turn a robot-frame direction into wheel speeds (AutoMoDe's ComputeWheelsVelocityFromVector).

    Facts a.0: with theta the angle of the vector in [0, 2 pi], a target strictly on the left
    (0 < theta < pi) gives right = 1 and left = cos(theta); otherwise left = 1 and
    right = cos(theta). Both are then scaled so that the faster wheel runs at 0.12 m/s.
    The `automode-bt-2018` profile floors cos(theta) at -0.5 (`cos_floor`).

    The reference divides 0 by 0 for the zero vector; no behaviour passes one (they replace
    short vectors by straight ahead), and here it gives both wheels 0 instead of NaN.

    Args:
        x: (...) float64 forward components.
        y: (...) float64 leftward components.
        cos_floor: lower bound of cos(theta), or None for no bound.

    Returns:
        (left, right): two (...) float64 wheel speeds, m/s, in [-0.12, 0.12].
    """
    length, angle = to_polar(x, y)
    theta = wrap_unsigned_from_atan2(angle)
    cosine = np.cos(theta)
    if cos_floor is not None:
        cosine = np.maximum(cos_floor, cosine)
    moving = length != 0.0
    on_left = moving & (theta > 0.0) & (theta < math.pi)
    left = np.where(on_left, cosine, 1.0)
    right = np.where(on_left, 1.0, cosine)
    fastest = np.maximum(np.abs(left), np.abs(right))
    with np.errstate(divide='ignore'):
        scale = np.where(moving, MAX_WHEEL_SPEED_M_S / fastest, 0.0)
    return left * scale, right * scale
