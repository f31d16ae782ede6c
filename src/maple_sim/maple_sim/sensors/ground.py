"""The RM1.1 ground sensor: the floor's grayscale under 3 points ahead of the robot.

The points sit at robot-frame offsets (0.03, -0.009), (0.03, 0) and (0.03, 0.009) m; each reads
`floor_grayscale_at` there (black 0, gray 0.498, white 1), the floor query the tracker's
objectives use too.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from maple_controller.reference_model import GROUND_SENSOR_OFFSETS_M
from maple_sim.arena.floor import floor_grayscale_at
from maple_sim.arena.mission import Mission

FloatArray = NDArray[np.float64]


def ground_points_m(position_m: FloatArray, cos_yaw: FloatArray, sin_yaw: FloatArray
                    ) -> FloatArray:
    """Return the arena-frame position of every ground sensor.

    Args:
        position_m: (B, N, 2) float64 centres, metres.
        cos_yaw: (B, N) float64 cosine of the headings.
        sin_yaw: (B, N) float64 sine of the headings.

    Returns:
        (B, N, 3, 2) float64, metres.
    """
    offsets = np.asarray(GROUND_SENSOR_OFFSETS_M)
    forward, left = offsets[:, 0], offsets[:, 1]
    cos, sin = cos_yaw[..., None], sin_yaw[..., None]
    x = position_m[..., 0, None] + cos * forward - sin * left
    y = position_m[..., 1, None] + sin * forward + cos * left
    return np.stack([x, y], axis=-1)


def ground_readings(position_m: FloatArray, cos_yaw: FloatArray, sin_yaw: FloatArray,
                    mission: Mission) -> FloatArray:
    """Return the noise-free ground readings of robots at (B, N, 2) metres.

    Args:
        position_m: (B, N, 2) float64 centres, metres.
        cos_yaw: (B, N) float64 cosine of the headings.
        sin_yaw: (B, N) float64 sine of the headings.
        mission: gives the floor.

    Returns:
        (B, N, 3) float64 in [0, 1].
    """
    return floor_grayscale_at(ground_points_m(position_m, cos_yaw, sin_yaw), mission)
