"""The RM1.1 range-and-bearing sensor: who hears whom, how far and in which direction.

Robot i receives robot j's message of this step when their centres are less than 0.7 m apart,
no third robot stands in the way, and the message survives the 0.85 loss. The emitters sit
0.052 m high, below the top of every e-puck (0.076 m), so a body that the centre-to-centre
segment passes through blocks it. The arena is convex, so its walls never stand between two
robots inside it. The reported range is 100 d - 7 cm for a centre distance d, and the bearing
is the sender's direction in the receiver's frame, in [-pi, pi].
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from maple_controller.reference_model import RAB_MAX_RANGE_M, RAB_RANGE_OFFSET_CM
from maple_sim.physics.epuck import EPUCK_RADIUS_M
from maple_sim.sensors import kernels

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

RAB_LOSS_PROBABILITY = 0.85
"""Probability that a message in range and in sight is dropped (the `.argos` files' value)."""

CENTIMETRES_PER_METRE = 100.0

_RADIUS_SQUARED_M2 = EPUCK_RADIUS_M * EPUCK_RADIUS_M
_CUTOFF_SQUARED_M2 = (RAB_MAX_RANGE_M * (1.0 + 1e-9)) ** 2  # generous pre-selection of pairs


def rab_readings(position_m: FloatArray, cos_yaw: FloatArray, sin_yaw: FloatArray,
                 rab_keys: NDArray[np.uint64], step: int,
                 loss_probability: float = RAB_LOSS_PROBABILITY
                 ) -> tuple[BoolArray, FloatArray, FloatArray]:
    """Return the messages every robot receives this step, indexed by sender.

    Loss draws are uniform(seed, RAB_LOSS, robot=receiver, step, draw=sender); a message is
    dropped when its draw is below the loss probability. A draw depends on its key alone, so
    which pairs are drawn does not matter: pairs in range draw, and only those with a
    surviving message are tested for line of sight, each unordered pair once.

    Args:
        position_m: (B, N, 2) float64 centres, metres.
        cos_yaw: (B, N) float64 cosine of the headings.
        sin_yaw: (B, N) float64 sine of the headings.
        rab_keys: (B, N) uint64 `stream_keys(seed, RAB_LOSS, receiver)`.
        step: the control step.
        loss_probability: the probability that a message in range and in sight is dropped
            (0 keeps every one, to see the pairs' geometry alone).

    Returns:
        received (B, N, S) bool, range_cm (B, N, S) float64 and bearing_rad (B, N, S) float64
        in [-pi, pi], with range and bearing 0 where nothing was received.
    """
    episode, receiver, sender = kernels.surviving_messages(
        position_m, rab_keys, step, _CUTOFF_SQUARED_M2, RAB_MAX_RANGE_M, loss_probability)
    num_robots = cos_yaw.shape[1]
    shape = (*cos_yaw.shape, num_robots)
    received, range_cm, bearing_rad = np.zeros(shape, dtype=np.bool_), np.zeros(shape), \
        np.zeros(shape)
    flat, bearing_y, bearing_x = kernels.messages_in_sight(
        position_m, cos_yaw, sin_yaw, episode, receiver, sender,
        _RADIUS_SQUARED_M2, CENTIMETRES_PER_METRE, RAB_RANGE_OFFSET_CM, received, range_cm)
    bearing_rad.reshape(-1)[flat] = np.arctan2(bearing_y, bearing_x)
    return received, range_cm, bearing_rad
