"""The RM1.1 light sensor: 8 readings of every unoccluded light, weighted by angle (facts e).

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
from maple_sim.poses import RobotPoses
from maple_sim.sensors import kernels
from maple_sim.sensors.walls import WallGeometry

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

LIGHT_SENSOR_HEIGHT_M = 0.032
"""Height of the light sensors above the floor (the e-puck's IR ring, shared with proximity)."""

EPUCK_HEIGHT_M = 0.076
"""Height of an e-puck body, the obstacle a line of sight to a light must clear."""

WALL_HEIGHT_M = 0.08
"""Height of the arena walls (facts section f: boxes 0.01 x 0.66 x 0.08 m)."""

LIGHT_DECAY = 2.0
"""The base reading of one light is exp(-LIGHT_DECAY * d), d = distance / intensity."""

LIGHT_MAX_SCALED_DISTANCE = 2.5
"""A light farther than this (distance / intensity) contributes nothing."""

_LABEL_ANGLES_RAD = np.asarray(LABEL_ANGLES_RAD, dtype=np.float64)


def light_values(poses: RobotPoses, mission: Mission) -> FloatArray:
    """Return the noise-free light readings of every robot, summed over the mission's lights.

    Args:
        poses: position_m (B, N, 2) and yaw_rad (B, N).
        mission: gives the lights and the walls.

    Returns:
        (B, N, 8) float64 >= 0 (not clamped; the noise step clamps), at `LABEL_ANGLES_RAD`.
    """
    return light_readings(poses.position_m, np.cos(poses.yaw_rad), np.sin(poses.yaw_rad),
                          lights_of(mission), WallGeometry.of(mission.arena))


@dataclass(frozen=True, eq=False)
class LightGeometry:
    """A light as the sensors see it, with the one fact about it that never changes.

    Attributes:
        light: the light.
        outside: True when the light lies outside the arena, so walls may hide it.
        source: (4,) float64 [x, y, z, intensity], as `kernels.light_sight` reads it.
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
    """Return `light_values` of robots at (B, N, 2) metres with (B, N) cos and sin of yaw.

    Args:
        position_m: (B, N, 2) float64 centres, metres.
        cos_yaw: (B, N) float64 cosine of the headings.
        sin_yaw: (B, N) float64 sine of the headings.
        lights: the mission's lights (`lights_of`).
        walls: the arena's walls.

    Returns:
        (B, N, 8) float64 >= 0.
    """
    total = np.zeros((*cos_yaw.shape, len(LABEL_ANGLES_RAD)))
    for light in lights:
        sight = _sight(position_m, cos_yaw, sin_yaw, light, walls)
        base = np.where(sight.scaled_distance <= LIGHT_MAX_SCALED_DISTANCE,
                        np.exp(-LIGHT_DECAY * sight.scaled_distance), 0.0)
        base = np.where(~sight.blocked, base, 0.0)
        bearing = np.arctan2(sight.bearing_y, sight.bearing_x)  # receiver frame
        total = total + base[..., None] * angular_weights(bearing)
    return total


def angular_weights(bearing_rad: FloatArray) -> FloatArray:
    """Return the share of a light at each bearing that each of the 8 sensors reads.

    Args:
        bearing_rad: (...) float64 robot-frame bearings of the light, radians.

    Returns:
        (..., 8) float64 in [0, 1]: 1 - 2 D / pi where D = |bearing - label angle| < pi / 2,
        else 0.
    """
    bearing = np.ascontiguousarray(bearing_rad, dtype=np.float64)
    weights = np.empty((*bearing.shape, _LABEL_ANGLES_RAD.size))
    kernels.angular_weights(bearing.reshape(-1), _LABEL_ANGLES_RAD,
                            weights.reshape(-1, _LABEL_ANGLES_RAD.size))
    return weights


def light_visible(poses: RobotPoses, light: Light, arena: Arena) -> BoolArray:
    """Return whether each robot has a clear line of sight to the light.

    Args:
        poses: position_m (B, N, 2).
        light: the light.
        arena: the walls, which only matter for a light outside them.

    Returns:
        (B, N) bool.
    """
    shape = poses.position_m.shape[:-1]  # any heading: cos 1, sin 0
    return ~_sight(poses.position_m, np.ones(shape), np.zeros(shape),
                   LightGeometry.of(light, arena), WallGeometry.of(arena)).blocked


@dataclass(frozen=True, eq=False)
class _Sight:
    """Every robot's line of sight to one light (B, N), as `kernels.light_sight` writes it."""

    scaled_distance: FloatArray  # 3-D sensor-to-light distance / intensity
    blocked: BoolArray  # a peer or a wall hides the light
    bearing_y: FloatArray  # the light's bearing in the robot frame is arctan2(y, x)
    bearing_x: FloatArray


def _sight(position_m: FloatArray, cos_yaw: FloatArray, sin_yaw: FloatArray,
           light: LightGeometry, walls: WallGeometry) -> _Sight:
    shape = cos_yaw.shape
    sight = _Sight(np.empty(shape), np.empty(shape, dtype=np.bool_), np.empty(shape),
                   np.empty(shape))
    kernels.light_sight(position_m, cos_yaw, sin_yaw, light.source, light.outside, walls.faces,
                        EPUCK_RADIUS_M * EPUCK_RADIUS_M, LIGHT_SENSOR_HEIGHT_M, EPUCK_HEIGHT_M,
                        WALL_HEIGHT_M, sight.scaled_distance, sight.blocked, sight.bearing_y,
                        sight.bearing_x)
    return sight
