"""The e-puck as a rigid body: the constants of the simulated robot."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from maple_controller.reference_model import AXLE_LENGTH_M, MAX_WHEEL_SPEED_M_S

EPUCK_RADIUS_M = 0.035
"""Radius of the e-puck's cylindrical body."""

EPUCK_MASS_KG = 0.4
"""Mass of the e-puck body."""

EPUCK_FRICTION = 0.7
"""Chipmunk friction coefficient of the body (ARGoS dynamics2d e-puck model)."""

EPUCK_ELASTICITY = 0.0
"""Chipmunk elasticity of the body: collisions do not bounce."""

EPUCK_MAX_FORCE_N = 1.5
"""Largest force the differential steering may exert to make the body follow its wheels."""

EPUCK_MAX_TORQUE_N_M = 1.5
"""Largest torque the differential steering may exert to make the body follow its wheels."""

WALL_FRICTION = 0.1
"""Friction of a non-movable box (ARGoS dynamics2d box model: "little friction to help
sliding away"); Chipmunk multiplies it with the robot's 0.7."""

WALL_ELASTICITY = 0.0
"""Elasticity of a non-movable box."""


def epuck_moment_of_inertia() -> float:
    """Return the moment of inertia (kg m^2) of the e-puck as a uniform disc about its centre."""
    return EPUCK_MASS_KG * EPUCK_RADIUS_M ** 2 / 2.0

def body_velocity(wheel_speeds_m_s: NDArray[np.float64], yaw_rad: NDArray[np.float64]
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the arena-frame body velocity a differential drive's two wheel speeds ask for.

    Args:
        wheel_speeds_m_s: (..., 2) float64 [left, right] wheel speeds, m/s.
        yaw_rad: (...) float64 headings, radians.

    Returns:
        (..., 2) float64 linear velocity in m/s and (...) float64 angular velocity in rad/s.
    """
    left, right = wheel_speeds_m_s[..., 0], wheel_speeds_m_s[..., 1]
    speed = (left + right) / 2.0
    linear = np.stack([speed * np.cos(yaw_rad), speed * np.sin(yaw_rad)], axis=-1)
    return linear, (right - left) / AXLE_LENGTH_M


__all__ = [
    'AXLE_LENGTH_M',
    'body_velocity',
    'EPUCK_ELASTICITY',
    'EPUCK_FRICTION',
    'EPUCK_MASS_KG',
    'EPUCK_MAX_FORCE_N',
    'EPUCK_MAX_TORQUE_N_M',
    'epuck_moment_of_inertia',
    'EPUCK_RADIUS_M',
    'MAX_WHEEL_SPEED_M_S',
    'WALL_ELASTICITY',
    'WALL_FRICTION',
]
