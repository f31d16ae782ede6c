"""The RM1.1 proximity sensor: 8 rays from the sensor ring against walls and peers.

Ray k leaves the ring (radius 0.036 m) at 11.25 + 45 k degrees from the heading and is 0.05 m
long. The distance d from the ring to the nearest wall face or peer body it meets gives the
value 298.701 d^2 - 36.8961 d + 1.08212, clamped to [0, 1]; a ray that meets nothing reads 0.
Reading k is reported at the k-th RM1.1 label angle (17, 50, 90, ... degrees), which is not
the ray's direction: the reference simulator's mismatch, kept on purpose
(docs/reference-model.md, "RM1.1").
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from maple_controller.reference_model import NUM_PROXIMITY, SENSOR_RING_RADIUS_M
from maple_sim.physics.epuck import EPUCK_RADIUS_M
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


def hit_distances(position_m: FloatArray, yaw_rad: FloatArray, walls: WallGeometry
                  ) -> FloatArray:
    """Return the distance along each proximity ray to the first wall face or peer it meets.

    A robot's own body never blocks its rays (they start outside it). Only the walls and
    peers within a ray's reach (0.086 m from the robot's centre) are cast; the others cannot
    be met within the ray's length.

    Args:
        position_m: (B, N, 2) float64 centres, metres.
        yaw_rad: (B, N) float64 headings of the sensor rings, radians.
        walls: the arena's walls; rays meet their inner faces.

    Returns:
        (B, N, 8) float64 metres from the ring, `geometry.NO_HIT` (inf) where nothing is met
        within the ray's 0.05 m.
    """
    hits = np.empty((*yaw_rad.shape, NUM_PROXIMITY))
    kernels.proximity_hits(position_m, yaw_rad, _RAY_ANGLES_RAD, walls.faces, walls.apothem_m,
                           SENSOR_RING_RADIUS_M, _REACH_M, _PEER_REACH_SQUARED_M2,
                           EPUCK_RADIUS_M * EPUCK_RADIUS_M, PROXIMITY_RANGE_M, hits)
    return hits
