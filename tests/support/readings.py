"""Hypothesis strategies and builders of valid RM1.1 batch values."""

from __future__ import annotations

import math

from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
import numpy as np

from maple_controller.reference_model import (
    AXLE_LENGTH_M,
    MAX_WHEEL_SPEED_M_S,
    RAB_RANGE_BOUNDS_CM,
    SensorReadings,
    WheelCommand,
)


def unit_floats(shape: tuple[int, ...]) -> st.SearchStrategy[np.ndarray]:
    return hnp.arrays(np.float64, shape, elements=st.floats(0.0, 1.0))


@st.composite
def sensor_readings(draw: st.DrawFn, max_episodes: int = 2, max_robots: int = 5,
                    min_episodes: int = 1, min_robots: int = 1) -> SensorReadings:
    """Any valid readings of B episodes of N robots (S = N senders)."""
    episodes = draw(st.integers(min_episodes, max_episodes))
    robots = draw(st.integers(min_robots, max_robots))
    batch = (episodes, robots)
    received = draw(hnp.arrays(np.bool_, (*batch, robots)))
    low, high = RAB_RANGE_BOUNDS_CM
    ranges = draw(hnp.arrays(np.float64, (*batch, robots), elements=st.floats(low, high)))
    bearings = draw(hnp.arrays(np.float64, (*batch, robots),
                               elements=st.floats(-math.pi, math.pi)))
    return SensorReadings(
        proximity=draw(unit_floats((*batch, 8))), light=draw(unit_floats((*batch, 8))),
        ground=draw(unit_floats((*batch, 3))), rab_received=received,
        rab_range_cm=np.where(received, ranges, 0.0),
        rab_bearing_rad=np.where(received, bearings, 0.0))


@st.composite
def wheel_commands(draw: st.DrawFn, max_episodes: int = 2, max_robots: int = 5) -> WheelCommand:
    """Any valid wheel command, built from wheel speeds in [-0.12, 0.12] m/s."""
    shape = (draw(st.integers(1, max_episodes)), draw(st.integers(1, max_robots)), 2)
    speeds = draw(hnp.arrays(np.float64, shape,
                             elements=st.floats(-MAX_WHEEL_SPEED_M_S, MAX_WHEEL_SPEED_M_S)))
    return WheelCommand.from_wheel_speeds(speeds)


def quiet_readings(episodes: int, robots: int) -> SensorReadings:
    """Readings of a robot that senses nothing: no obstacle, no light, gray floor, no peer."""
    batch = (episodes, robots)
    return SensorReadings(
        proximity=np.zeros((*batch, 8)), light=np.zeros((*batch, 8)),
        ground=np.full((*batch, 3), 127 / 255), rab_received=np.zeros((*batch, robots), bool),
        rab_range_cm=np.zeros((*batch, robots)), rab_bearing_rad=np.zeros((*batch, robots)))


def synthetic_readings(seed: int, num_episodes: int, num_robots: int,
                       steps: int) -> list[SensorReadings]:
    """Readings that exercise every module: obstacles, light, floors that change in runs of a
    few steps (so the ground majority flips), and messages from the other robots."""
    rng = np.random.default_rng(seed)
    shape = (num_episodes, num_robots)
    floor = rng.choice([0.0, 0.498, 1.0], size=shape)
    sequence = []
    for _ in range(steps):
        change = rng.random(shape) < 0.15
        floor = np.where(change, rng.choice([0.0, 0.498, 1.0], size=shape), floor)
        ground = np.clip(floor[..., None] + rng.uniform(-0.05, 0.05, (*shape, 3)), 0.0, 1.0)
        proximity = np.where(rng.random((*shape, 8)) < 0.2, rng.random((*shape, 8)), 0.0)
        light = np.where(rng.random((*shape, 8)) < 0.4, rng.random((*shape, 8)), 0.0)
        received = rng.random((*shape, num_robots)) < 0.3
        sequence.append(SensorReadings(
            proximity=proximity, light=light, ground=ground, rab_received=received,
            rab_range_cm=np.where(received, rng.uniform(-7.0, 63.0, received.shape), 0.0),
            rab_bearing_rad=np.where(received, rng.uniform(-3.1, 3.1, received.shape), 0.0)))
    return sequence


__all__ = ['AXLE_LENGTH_M', 'quiet_readings', 'sensor_readings', 'synthetic_readings',
           'wheel_commands']
