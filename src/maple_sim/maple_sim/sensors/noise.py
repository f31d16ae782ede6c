"""RM1.1 noise: sensor noise with clamping and multiplicative wheel noise, from keyed randomness.

Facts section e. Every draw is `randomness.uniform` or `randomness.standard_normal` keyed by
(episode seed, purpose, robot index, control step, draw), with the sensor or wheel index as the
draw, so a robot's noise depends on nothing else: not on the batch it runs in, not on the other
robots, not on how many draws were made before. The readings stay float64 from here to the
messages (whose fields are float64), so the only rounding is the float64 arithmetic done here,
the same on the batch path and the node path.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math

import numpy as np
from numpy.typing import NDArray

from maple_controller.randomness import check_seed, Stream, stream_keys
from maple_controller.reference_model import NUM_GROUND, NUM_LIGHT, NUM_PROXIMITY
from maple_sim.sensors import kernels

FloatArray = NDArray[np.float64]
SeedArray = NDArray[np.uint64]

SENSOR_NOISE_LEVEL = 0.05
"""Half-width of the uniform noise added to proximity, light and ground readings."""

WHEEL_NOISE_STD_DEV = 0.05
"""Standard deviation of the relative wheel-speed noise: v <- v * (1 + N(0, 0.05))."""

READING_BOUNDS = (0.0, 1.0)
"""Proximity, light and ground readings are clamped to this interval after the noise."""

SENSOR_STREAMS = (Stream.PROXIMITY_NOISE, Stream.LIGHT_NOISE, Stream.GROUND_NOISE)
"""The streams of the noisy sensors, in the order `StepNoise` carries them."""

_SENSOR_COUNTS = (NUM_PROXIMITY, NUM_LIGHT, NUM_GROUND)
_SENSOR_COUNT_ARRAY = np.array(_SENSOR_COUNTS, dtype=np.intp)


def seed_array(seeds: Sequence[int] | NDArray[np.integer]) -> SeedArray:
    """Return checked episode seeds as a (B,) uint64 array.

    Args:
        seeds: (B,) integers in [0, 2**64 - 1].

    Returns:
        (B,) uint64.

    Raises:
        SeedError: naming the index of a seed that is not such an integer.
    """
    return np.array([check_seed(seed, f'seeds[{i}]') for i, seed in enumerate(seeds)],
                    dtype=np.uint64)


@dataclass(frozen=True, eq=False)
class StepNoise:
    """Every random number one control step of a batch needs, drawn in a few array calls.

    Attributes:
        proximity: (B, N, 8) float64 U(-0.05, 0.05) noise: sensor k of a robot reads
            0.05 * (2 uniform(seed, PROXIMITY_NOISE, robot, step, draw=k) - 1).
        light: (B, N, 8) float64, likewise on LIGHT_NOISE.
        ground: (B, N, 3) float64, likewise on GROUND_NOISE.
        rab_keys: (B, N) uint64 `stream_keys` of RAB_LOSS per receiver; finish a loss draw
            with the uniform draw of `rab_keys[b, i]` at (step, sender).
    """

    proximity: FloatArray
    light: FloatArray
    ground: FloatArray
    rab_keys: SeedArray


@dataclass(frozen=True, eq=False)
class NoiseKeys:
    """The per-episode part of every noise key of a batch, computed once per episode.

    `uniform(seed, stream, robot, step, draw)` mixes (seed, stream, robot) first; these keys
    hold that part, so a step only mixes in the step and the draw: every number equals
    `uniform` (or `standard_normal`) of its full key, bit for bit.

    Attributes:
        sensor: (B, N, 3) uint64 keys of `SENSOR_STREAMS` per robot.
        wheel: (B, N, 1) uint64 keys of WHEEL_NOISE per robot.
        rab: (B, N) uint64 keys of RAB_LOSS per receiver.
    """

    sensor: SeedArray
    wheel: SeedArray
    rab: SeedArray

    @classmethod
    def for_episodes(cls, seeds: SeedArray, num_robots: int) -> NoiseKeys:
        """Return the keys of B episodes of N robots, (B,) uint64 checked `seeds`."""
        robots = np.arange(num_robots, dtype=np.int64)[None, :, None]
        streams = np.array([*SENSOR_STREAMS, Stream.WHEEL_NOISE, Stream.RAB_LOSS])
        keys = stream_keys(seeds[:, None, None], streams[None, None, :], robots)
        return cls(sensor=keys[..., :3], wheel=keys[..., 3:4], rab=keys[..., 4])

    def take(self, episodes: NDArray[np.intp]) -> NoiseKeys:
        """Return the keys of some episodes, (E,) indices into the batch."""
        return NoiseKeys(sensor=self.sensor[episodes], wheel=self.wheel[episodes],
                         rab=self.rab[episodes])

    def step_noise(self, step: int) -> StepNoise:
        """Return the sensor noise and the loss keys of control step `step`."""
        noise = np.empty((*self.sensor.shape[:2], sum(_SENSOR_COUNTS)))
        kernels.sensor_noise(self.sensor, step, _SENSOR_COUNT_ARRAY, SENSOR_NOISE_LEVEL, noise)
        proximity, light, ground = np.split(noise, np.cumsum(_SENSOR_COUNTS)[:-1], axis=-1)
        return StepNoise(proximity=proximity, light=light, ground=ground, rab_keys=self.rab)

    def wheel_factors(self, step: int) -> FloatArray:
        """Return the factors the motors run at: v * (1 + N(0, 0.05)), unclamped.

        Wheel w (0 left, 1 right) of a robot draws
        standard_normal(seed, WHEEL_NOISE, robot, step, draw=w).

        Returns:
            (B, N, 2) float64.
        """
        draws = np.empty((*self.wheel.shape[:2], 4))
        kernels.uniform_draws(self.wheel[..., 0], step, draws)
        radius_u, angle_u = 1.0 - draws[..., 0::2], draws[..., 1::2]
        normal = np.sqrt(-2.0 * np.log(radius_u)) * np.cos(2.0 * math.pi * angle_u)
        return 1.0 + WHEEL_NOISE_STD_DEV * normal
