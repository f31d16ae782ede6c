"""The RM1.1 light sensor: 8 readings of every unoccluded light, weighted by angle.

For each light of intensity I, seen from a robot along a clear line of sight, d is the 3-D
distance from the robot's sensors to the light divided by I; the light contributes
exp(-2 d) when d <= 2.5 (else nothing), times 1 - 2 D / pi to the reading at label angle k,
where D < pi / 2 is the angle between the light's bearing and that label angle.
Contributions of several lights add up.

Line of sight is a 3-D segment from the robot's centre, at the height of its sensor ring, to
the light. Any other robot (a cylinder 0.076 m high) or wall (0.08 m high) that the segment
passes through blocks it. Since the segment climbs towards the light, it is lowest where it
enters an obstacle, so the obstacle blocks when the segment is no higher than the obstacle
there. A light inside the convex arena can only be hidden by robots; a light outside it, such
as the foraging light behind the south wall, also by the walls, but only for a robot close
enough to the wall that the segment is still below the wall top when it reaches it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from maple_controller.reference_model import LABEL_ANGLES_RAD
from maple_sim.arena.geometry import Arena
from maple_sim.arena.mission import Light, Mission
from maple_sim.physics.epuck import EPUCK_RADIUS_M
from maple_sim.sensors import kernels
from maple_sim.sensors.walls import WallGeometry

FloatArray = NDArray[np.float64]

LIGHT_SENSOR_HEIGHT_M = 0.032
"""Height of the light sensors above the floor (the e-puck's IR ring, shared with proximity)."""

EPUCK_HEIGHT_M = 0.076
"""Height of an e-puck body, the obstacle a line of sight to a light must clear."""

WALL_HEIGHT_M = 0.08
"""Height of the arena walls (the reference's boxes are 0.01 x 0.66 x 0.08 m)."""

LIGHT_DECAY = 2.0
"""The base reading of one light is exp(-LIGHT_DECAY * d), d = distance / intensity."""

LIGHT_MAX_SCALED_DISTANCE = 2.5
"""A light farther than this (distance / intensity) contributes nothing."""

_LABEL_ANGLES_RAD = np.asarray(LABEL_ANGLES_RAD, dtype=np.float64)
_MODEL = np.array([EPUCK_RADIUS_M * EPUCK_RADIUS_M, LIGHT_SENSOR_HEIGHT_M, EPUCK_HEIGHT_M,
                   WALL_HEIGHT_M, LIGHT_DECAY, LIGHT_MAX_SCALED_DISTANCE])
"""The numbers of the light model, as `kernels.add_light` reads them."""


@dataclass(frozen=True, eq=False)
class LightGeometry:
    """A light as the sensors see it, with the one fact about it that never changes.

    Attributes:
        light: the light.
        outside: True when the light lies outside the arena, so walls may hide it.
        source: (4,) float64 [x, y, z, intensity], as `kernels.add_light` reads it.
    """

    light: Light
    outside: bool
    source: FloatArray

    @classmethod
    def of(cls, light: Light, arena: Arena) -> LightGeometry:
        """Return `light` as the sensors see it in `arena`."""
        return cls(light, not arena.inner_boundary.contains(light.position_m[:2]),
                   np.array([*light.position_m, light.intensity], dtype=np.float64))


def lights_of(mission: Mission) -> tuple[LightGeometry, ...]:
    """Return the mission's lights, each with whether it lies outside the arena."""
    return tuple(LightGeometry.of(light, mission.arena) for light in mission.lights)


def light_readings(position_m: FloatArray, cos_yaw: FloatArray, sin_yaw: FloatArray,
                   lights: tuple[LightGeometry, ...], walls: WallGeometry) -> FloatArray:
    """Return the noise-free light readings of every robot, summed over the mission's lights.

    Args:
        position_m: (B, N, 2) float64 centres, metres.
        cos_yaw: (B, N) float64 cosine of the headings.
        sin_yaw: (B, N) float64 sine of the headings.
        lights: the mission's lights (`lights_of`).
        walls: the arena's walls.

    Returns:
        (B, N, 8) float64 >= 0 (not clamped; the noise step clamps), at `LABEL_ANGLES_RAD`.
    """
    total = np.zeros((*cos_yaw.shape, len(LABEL_ANGLES_RAD)))
    for light in lights:
        kernels.add_light(position_m, cos_yaw, sin_yaw, light.source, light.outside,
                          walls.faces, _MODEL, _LABEL_ANGLES_RAD, total)
    return total
