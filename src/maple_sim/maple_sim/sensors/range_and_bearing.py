"""The RM1.1 range-and-bearing sensor: who hears whom, how far and in which direction (facts e).

Robot i receives robot j's message of this step when their centres are less than 0.7 m apart,
no third robot stands in the way, and the message survives the 0.85 loss. The emitters sit
0.052 m high, below the top of every e-puck (0.076 m), so a body that the centre-to-centre
segment passes through blocks it. The arena is convex, so its walls never stand between two
robots inside it. The reported range is 100 d - 7 cm for a centre distance d, and the bearing
is the sender's direction in the receiver's frame, in [-pi, pi].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from maple_controller.randomness import Stream, stream_keys
from maple_controller.reference_model import RAB_MAX_RANGE_M, RAB_RANGE_OFFSET_CM
from maple_sim.physics.epuck import EPUCK_RADIUS_M
from maple_sim.poses import RobotPoses
from maple_sim.sensors import kernels

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

RAB_LOSS_PROBABILITY = 0.85
"""Probability that a message in range and in sight is dropped (the `.argos` files' value)."""

CENTIMETRES_PER_METRE = 100.0

_RADIUS_SQUARED_M2 = EPUCK_RADIUS_M * EPUCK_RADIUS_M
_CUTOFF_SQUARED_M2 = (RAB_MAX_RANGE_M * (1.0 + 1e-9)) ** 2  # generous pre-selection of pairs


@dataclass(frozen=True, eq=False)
class RabGeometry:
    """Every receiver-sender pair's geometry, before message loss.

    Attributes:
        in_reach: (B, N, S) bool, sender j closer than 0.7 m to receiver i, in sight, j != i.
        range_cm: (B, N, S) float64, 100 * centre distance - 7 cm, for every pair.
        bearing_rad: (B, N, S) float64 in [-pi, pi], sender direction in the receiver frame.
    """

    in_reach: BoolArray
    range_cm: FloatArray
    bearing_rad: FloatArray


def rab_geometry(poses: RobotPoses) -> RabGeometry:
    """Return range, bearing and reachability of every sender for every receiver.

    Args:
        poses: position_m (B, N, 2) and yaw_rad (B, N).

    Returns:
        The pair geometry, indexed [episode, receiver, sender].
    """
    position = poses.position_m
    offset = position[:, None, :, :] - position[:, :, None, :]  # [b, i, j] = p_j - p_i
    distance = np.hypot(offset[..., 0], offset[..., 1])
    others = ~np.eye(position.shape[1], dtype=np.bool_)[None]
    cos = np.cos(poses.yaw_rad)[..., None]
    sin = np.sin(poses.yaw_rad)[..., None]
    bearing = np.arctan2(cos * offset[..., 1] - sin * offset[..., 0],
                         cos * offset[..., 0] + sin * offset[..., 1])
    range_cm = CENTIMETRES_PER_METRE * distance - RAB_RANGE_OFFSET_CM
    in_range = others & (distance < RAB_MAX_RANGE_M)
    return RabGeometry(in_reach=in_range & in_sight(position, in_range),
                       range_cm=range_cm, bearing_rad=bearing)


def in_sight(position_m: FloatArray, pairs: BoolArray) -> BoolArray:
    """Return whether no third robot's body lies on the segment between two centres.

    Only the pairs asked for are tested (each unordered pair once, the answer being the same
    both ways); the others are reported in sight.

    Args:
        position_m: (B, N, 2) float64 robot centres, metres.
        pairs: (B, N, N) bool, the [b, i, j] pairs to test, symmetric.

    Returns:
        (B, N, N) bool, symmetric.
    """
    episode, first, second = np.nonzero(np.triu(pairs, k=1))
    sight = np.ones(pairs.shape, dtype=np.bool_)
    clear = kernels.clear_lines(np.ascontiguousarray(position_m, dtype=np.float64), episode,
                                first, second, _RADIUS_SQUARED_M2)
    sight[episode, first, second] = clear
    sight[episode, second, first] = clear
    return sight


def rab_messages(poses: RobotPoses, seeds: NDArray[np.uint64], step: int
                 ) -> tuple[BoolArray, FloatArray, FloatArray]:
    """Return the messages every robot receives this step, indexed by sender.

    Loss draws are uniform(seed, RAB_LOSS, robot=receiver, step, draw=sender); a message is
    dropped when its draw is below 0.85. A draw depends on its key alone, so which pairs are
    drawn does not matter: pairs in range draw, and only those with a surviving message in
    either direction are tested for line of sight.

    Args:
        poses: position_m (B, N, 2) and yaw_rad (B, N).
        seeds: (B,) uint64 episode seeds.
        step: the control step.

    Returns:
        received (B, N, S) bool, range_cm (B, N, S) float64 and bearing_rad (B, N, S) float64,
        with range and bearing 0 where nothing was received.
    """
    receivers = np.arange(poses.yaw_rad.shape[1], dtype=np.int64)
    keys = stream_keys(np.asarray(seeds, dtype=np.uint64)[:, None], Stream.RAB_LOSS,
                       receivers[None, :])
    return rab_readings(poses.position_m, np.cos(poses.yaw_rad), np.sin(poses.yaw_rad), keys,
                        step)


def rab_readings(position_m: FloatArray, cos_yaw: FloatArray, sin_yaw: FloatArray,
                 rab_keys: NDArray[np.uint64], step: int
                 ) -> tuple[BoolArray, FloatArray, FloatArray]:
    """Return `rab_messages` of robots at (B, N, 2) metres with (B, N) cos and sin of yaw.

    Args:
        position_m: (B, N, 2) float64 centres, metres.
        cos_yaw: (B, N) float64 cosine of the headings.
        sin_yaw: (B, N) float64 sine of the headings.
        rab_keys: (B, N) uint64 `stream_keys(seed, RAB_LOSS, receiver)`.
        step: the control step.

    Returns:
        received, range_cm and bearing_rad, each (B, N, S), as `rab_messages`.
    """
    episode, receiver, sender = kernels.surviving_messages(
        position_m, rab_keys, step, _CUTOFF_SQUARED_M2, RAB_MAX_RANGE_M, RAB_LOSS_PROBABILITY)
    num_robots = cos_yaw.shape[1]
    shape = (*cos_yaw.shape, num_robots)
    received, range_cm, bearing_rad = np.zeros(shape, dtype=np.bool_), np.zeros(shape), \
        np.zeros(shape)
    flat, bearing_y, bearing_x = kernels.messages_in_sight(
        position_m, cos_yaw, sin_yaw, episode, receiver, sender,
        _RADIUS_SQUARED_M2, CENTIMETRES_PER_METRE, RAB_RANGE_OFFSET_CM, received, range_cm)
    bearing_rad.reshape(-1)[flat] = np.arctan2(bearing_y, bearing_x)
    return received, range_cm, bearing_rad
