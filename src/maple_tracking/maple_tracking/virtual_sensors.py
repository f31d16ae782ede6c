"""Virtual sensors from tracked poses: range-and-bearing and ground, as RM1.1 models them.

A lab without range-and-bearing boards (or without ground modules) computes what each robot
would sense from the tracker's poses and the mission: the messages of neighbours within
0.7 m in sight, with RM1.1's 0.85 loss drawn as the simulator draws it (uniform(seed,
RAB_LOSS, receiver, step, draw=sender)), and the floor under the ground sensors with RM1.1's
noise (uniform(seed, GROUND_NOISE, robot, step, draw=sensor)). Both are the simulator's own
functions, so a tracked swarm at the simulator's poses reads what the simulated one does.

A robot that is not tracked this step is moved far out of the arena for the computation:
it neither sends, receives nor blocks a message, and every other robot keeps its own draws.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from maple_sim.arena.mission import Mission
from maple_sim.sensors.ground import ground_readings
from maple_sim.sensors.noise import NoiseKeys, READING_BOUNDS, seed_array
from maple_sim.sensors.range_and_bearing import rab_readings

_FAR_AWAY_M = 1000.0
"""Where untracked robots are put: farther from the arena and from one another than 0.7 m."""


@dataclass(frozen=True, eq=False)
class VirtualReadings:
    """What the virtual sensors give every robot at one step.

    Attributes:
        rab_received: (N, N) bool, [receiver, sender].
        rab_range_cm: (N, N) float64.
        rab_bearing_rad: (N, N) float64.
        ground: (N, 3) float64 in [0, 1].
    """

    rab_received: NDArray[np.bool_]
    rab_range_cm: NDArray[np.float64]
    rab_bearing_rad: NDArray[np.float64]
    ground: NDArray[np.float64]


class VirtualSensors:
    """The virtual sensors of one trial: its mission, its seed and its swarm size."""

    def __init__(self, mission: Mission, seed: int) -> None:
        self.mission = mission
        self._noise = NoiseKeys.for_episodes(seed_array([seed]), mission.num_robots)

    def readings(self, position_m: Sequence[Sequence[float]], yaw_rad: Sequence[float],
                 tracked: Sequence[bool], step: int) -> VirtualReadings:
        """Return every robot's virtual readings at control step `step`.

        Args:
            position_m: N (x, y) centres in the arena frame.
            yaw_rad: N headings.
            tracked: which robots are tracked this step (the others take no part).
            step: the control step, which keys the draws.
        """
        position = np.array(position_m, dtype=np.float64).reshape(1, -1, 2)
        lost = ~np.asarray(tracked, dtype=bool)
        position[0, lost] = _FAR_AWAY_M * (1.0 + np.flatnonzero(lost)[:, None])
        yaw = np.asarray(yaw_rad, dtype=np.float64).reshape(1, -1)
        cos_yaw, sin_yaw = np.cos(yaw), np.sin(yaw)
        received, range_cm, bearing = rab_readings(position, cos_yaw, sin_yaw,
                                                   self._noise.rab, step)
        floor = ground_readings(position, cos_yaw, sin_yaw, self.mission)
        ground = np.clip(floor + self._noise.step_noise(step).ground, *READING_BOUNDS)
        return VirtualReadings(received[0], range_cm[0], bearing[0], ground[0])
