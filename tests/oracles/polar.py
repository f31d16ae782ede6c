"""ARGoS' general angle normalisations, for tests only: the product runs their specialisations.

`polar.wrap_unsigned_from_atan2` is `wrap_unsigned` for the angles atan2 gives; these are the
general forms it is checked against.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from maple_controller.polar import TWO_PI
from maple_controller.validation import FloatArray


def wrap_signed(angle_rad: ArrayLike) -> FloatArray:
    """Wrap angles into [-pi, pi], as ARGoS' `SignedNormalize` does.

    Angles already inside the closed interval are returned unchanged (so both -pi and pi
    stay as they are); the others are shifted by a multiple of 2 pi.

    Args:
        angle_rad: (...) float64 angles, radians.

    Returns:
        (...) float64 angles in [-pi, pi], radians.
    """
    angle = np.asarray(angle_rad, dtype=np.float64)
    inside = (angle >= -math.pi) & (angle <= math.pi)
    return np.where(inside, angle, np.mod(angle + math.pi, TWO_PI) - math.pi)


def wrap_unsigned(angle_rad: ArrayLike) -> FloatArray:
    """Wrap angles into [0, 2 pi], as ARGoS' `UnsignedNormalize` does.

    Args:
        angle_rad: (...) float64 angles, radians.

    Returns:
        (...) float64 angles in [0, 2 pi], radians; those already inside are unchanged.
    """
    angle = np.asarray(angle_rad, dtype=np.float64)
    inside = (angle >= 0.0) & (angle <= TWO_PI)
    return np.where(inside, angle, np.mod(angle, TWO_PI))
