"""The RM1.1 proximity sensor: 8 rays from the sensor ring against walls and peers (facts e).

Ray k leaves the ring (radius 0.036 m) at 11.25 + 45 k degrees from the heading and is 0.05 m
long. The distance d from the ring to the nearest wall face or peer body it meets gives the
value 298.701 d^2 - 36.8961 d + 1.08212, clamped to [0, 1]; a ray that meets nothing reads 0.
Reading k is reported at the k-th RM1.1 label angle (17, 50, 90, ... degrees), which is not
the ray's direction: the reference simulator's mismatch, kept on purpose (SPEC section 1).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from maple_controller.reference_model import NUM_PROXIMITY, SENSOR_RING_RADIUS_M
from maple_sim.arena.geometry import Arena
from maple_sim.physics.epuck import EPUCK_RADIUS_M
from maple_sim.poses import RobotPoses
from maple_sim.sensors import kernels
from maple_sim.sensors.walls import WallGeometry

FloatArray = NDArray[np.float64]

PROXIMITY_RANGE_M = 0.05
"""Length of each proximity ray, measured from the sensor ring."""

PROXIMITY_RAY_OFFSET_RAD = math.radians(11.25)
PROXIMITY_RAY_SPACING_RAD = math.radians(45.0)
"""Ray k points at PROXIMITY_RAY_OFFSET_RAD + k * PROXIMITY_RAY_SPACING_RAD (robot frame)."""

PROXIMITY_RESPONSE = (298.701, -36.8961, 1.08212)
"""Coefficients (d^2, d, 1) of the reading as a function of the hit distance d in metres."""

_REACH_M = SENSOR_RING_RADIUS_M + PROXIMITY_RANGE_M + 1e-9  # farthest ray point from the centre
_PEER_REACH_SQUARED_M2 = (_REACH_M + EPUCK_RADIUS_M) ** 2  # a peer centre farther is never met


def ray_angles_rad() -> FloatArray:
    """Return (8,) float64, the robot-frame directions of the simulated rays, radians."""
    return PROXIMITY_RAY_OFFSET_RAD + PROXIMITY_RAY_SPACING_RAD * np.arange(NUM_PROXIMITY)


_RAY_ANGLES_RAD = ray_angles_rad()


def proximity_response(distance_m: FloatArray) -> FloatArray:
    """Return the noise-free reading for each hit distance (0 beyond the ray's range).

    Args:
        distance_m: (...) float64 distances from the ring to the hit, metres (inf: no hit).

    Returns:
        (...) float64 in [0, 1].
    """
    square, linear, constant = PROXIMITY_RESPONSE
    hit = distance_m <= PROXIMITY_RANGE_M
    near = np.where(hit, distance_m, 0.0)
    value = (square * near + linear) * near + constant
    return np.where(hit, np.clip(value, 0.0, 1.0), 0.0)


def ring_rays(poses: RobotPoses) -> tuple[FloatArray, FloatArray]:
    """Return where the 8 proximity rays of every robot start and where they point.

    Args:
        poses: position_m (B, N, 2) and yaw_rad (B, N).

    Returns:
        (B, N, 8, 2) float64 origins on the ring, metres, and (B, N, 8, 2) unit directions.
    """
    angles = poses.yaw_rad[..., None] + _RAY_ANGLES_RAD
    directions = np.stack([np.cos(angles), np.sin(angles)], axis=-1)
    return poses.position_m[..., None, :] + SENSOR_RING_RADIUS_M * directions, directions


def ray_hit_distances(poses: RobotPoses, arena: Arena) -> FloatArray:
    """Return the distance along each proximity ray to the first wall face or peer it meets.

    A robot's own body never blocks its rays (they start outside it).

    Args:
        poses: position_m (B, N, 2) and yaw_rad (B, N).
        arena: the walls; rays meet their inner faces.

    Returns:
        (B, N, 8) float64 metres from the ring, `geometry.NO_HIT` (inf) where nothing is met
        within the ray's 0.05 m.
    """
    return hit_distances(poses.position_m, poses.yaw_rad, WallGeometry.of(arena))


def hit_distances(position_m: FloatArray, yaw_rad: FloatArray, walls: WallGeometry
                  ) -> FloatArray:
    """Return `ray_hit_distances` of robots at (B, N, 2) metres whose rings face (B, N) rad.

    Only the walls and peers within a ray's reach (0.086 m from the robot's centre) are
    cast; the others cannot be met within the ray's length.
    """
    hits = np.empty((*yaw_rad.shape, NUM_PROXIMITY))
    kernels.proximity_hits(position_m, yaw_rad, _RAY_ANGLES_RAD, walls.faces, walls.apothem_m,
                           SENSOR_RING_RADIUS_M, _REACH_M, _PEER_REACH_SQUARED_M2,
                           EPUCK_RADIUS_M * EPUCK_RADIUS_M, PROXIMITY_RANGE_M, hits)
    return hits


def proximity_values(poses: RobotPoses, arena: Arena) -> FloatArray:
    """Return the noise-free proximity readings of every robot.

    Args:
        poses: position_m (B, N, 2) and yaw_rad (B, N).
        arena: the walls.

    Returns:
        (B, N, 8) float64 in [0, 1]; reading k belongs to `LABEL_ANGLES_RAD[k]`.
    """
    return proximity_response(ray_hit_distances(poses, arena))
