"""The whole RM1.1 sensor suite of one step: every sensor model plus its noise.

The models are described in docs/reference-model.md, "RM1.1".

The one code path both users take: the batch simulation and the simulator node, so a robot
senses the same numbers on both. `BatchSensing` holds what does not change during an
episode (each mission's walls and lights, each robot's noise keys) and senses a whole batch
per step: each sensor's geometry in one compiled call (`kernels`), all the noise in one draw.
"""

from __future__ import annotations

from collections.abc import Sequence
import dataclasses
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from maple_controller.reference_model import (
    NUM_GROUND,
    NUM_LIGHT,
    NUM_PROXIMITY,
    READINGS_FIELDS,
    SensorReadings,
)
from maple_sim.arena.mission import Mission
from maple_sim.poses import RobotPoses
from maple_sim.robot_model import noise_scales
from maple_sim.sensors.ground import ground_readings
from maple_sim.sensors.light import light_readings, LightGeometry, lights_of
from maple_sim.sensors.noise import NoiseKeys, READING_BOUNDS, seed_array, StepNoise
from maple_sim.sensors.proximity import hit_distances, proximity_response
from maple_sim.sensors.range_and_bearing import rab_readings
from maple_sim.sensors.walls import WallGeometry

FloatArray = NDArray[np.float64]


def sense(poses: RobotPoses, mission: Mission, step: int,
          seeds: Sequence[int] | NDArray[np.integer]) -> SensorReadings:
    """Return what every robot senses at control step `step`.

    Args:
        poses: position_m (B, N, 2) and yaw_rad (B, N), the robots of B episodes of `mission`.
        mission: gives the walls, the floor and the lights.
        step: the control step (keys the noise and message loss), >= 0.
        seeds: (B,) episode seeds, integers in [0, 2**64 - 1].

    Returns:
        The raw RM1.1 readings, (B, N, ...), range-and-bearing indexed by sender (B, N, N).

    Raises:
        SeedError: on a bad seed.
        ValueError: if the number of seeds is not B.
    """
    checked = seed_array(seeds)
    if checked.shape[0] != poses.yaw_rad.shape[0]:
        raise ValueError(f'expected {poses.yaw_rad.shape[0]} seeds, got {checked.shape[0]}')
    sensing = BatchSensing((mission,) * checked.shape[0], checked, poses.yaw_rad.shape[1])
    return sensing.sense(poses.position_m, poses.yaw_rad, step)


@dataclass(frozen=True, eq=False)
class MissionSensing:
    """What the sensors need of one mission, computed once: its walls and its lights.

    Attributes:
        mission: the mission (its floor answers the ground sensor).
        walls: the arena's walls.
        lights: the lights, each with whether walls may hide it.
        episodes: (E,) sorted indices of the batch's episodes that play this mission.
    """

    mission: Mission
    walls: WallGeometry
    lights: tuple[LightGeometry, ...]
    episodes: NDArray[np.intp]

    def values(self, pose: _Pose) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Return noise-free proximity (E, N, 8), light (E, N, 8) and ground (E, N, 3)."""
        model = self.mission.robot_model
        light = light_readings(pose.position_m, pose.cos_yaw, pose.sin_yaw, self.lights,
                               self.walls)
        ground = ground_readings(pose.position_m, pose.cos_yaw, pose.sin_yaw, self.mission)
        if model.is_reference:
            return (proximity_response(hit_distances(pose.position_m, pose.yaw_rad, self.walls)),
                    light, ground)
        ring_yaw = pose.yaw_rad + model.proximity_angle_error_rad
        return (model.proximity_gain * proximity_response(
                    hit_distances(pose.position_m, ring_yaw, self.walls)),
                model.light_gain * light, ground)


@dataclass(frozen=True, eq=False)
class _Pose:
    """The robots of E episodes: (E, N, 2) centres and (E, N) headings with their cos, sin."""

    position_m: FloatArray
    yaw_rad: FloatArray
    cos_yaw: FloatArray
    sin_yaw: FloatArray

    def take(self, episodes: NDArray[np.intp]) -> _Pose:
        """Return the robots of some episodes, (E,) indices."""
        return _Pose(np.ascontiguousarray(self.position_m[episodes]), self.yaw_rad[episodes],
                     self.cos_yaw[episodes], self.sin_yaw[episodes])


class BatchSensing:
    """The sensor suite of B episodes (possibly of several missions), ready to sense a step.

    Args:
        missions: (B,) the mission of each episode, all with N robots.
        seeds: (B,) uint64 checked episode seeds.
        num_robots: N.
    """

    def __init__(self, missions: Sequence[Mission], seeds: NDArray[np.uint64],
                 num_robots: int) -> None:
        self._groups = tuple(
            MissionSensing(mission, WallGeometry.of(mission.arena), lights_of(mission),
                           episodes)
            for mission, episodes in mission_groups(tuple(missions)))
        self._keys = NoiseKeys.for_episodes(seeds, num_robots)
        self._noise_scales = noise_scales(tuple(mission.robot_model for mission in missions))

    @property
    def keys(self) -> NoiseKeys:
        """The noise keys of the batch's robots."""
        return self._keys

    def sense(self, position_m: FloatArray, yaw_rad: FloatArray, step: int) -> SensorReadings:
        """Return the readings of step `step` of robots at (B, N, 2) metres and (B, N) rad."""
        pose = _Pose(np.ascontiguousarray(position_m, dtype=np.float64), yaw_rad,
                     np.cos(yaw_rad), np.sin(yaw_rad))
        noise = _scaled(self._keys.step_noise(step), self._noise_scales)
        received, range_cm, bearing_rad = rab_readings(pose.position_m, pose.cos_yaw,
                                                       pose.sin_yaw, noise.rab_keys, step)
        proximity, light, ground = self._values(pose)
        return trusted_readings(
            proximity=_noisy(proximity, noise.proximity), light=_noisy(light, noise.light),
            ground=_noisy(ground, noise.ground), rab_received=received,
            rab_range_cm=range_cm, rab_bearing_rad=bearing_rad)

    def _values(self, pose: _Pose) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Return the noise-free proximity, light and ground readings of the whole batch."""
        if len(self._groups) == 1:
            return self._groups[0].values(pose)
        shape = pose.yaw_rad.shape
        merged = tuple(np.zeros((*shape, count)) for count in (NUM_PROXIMITY, NUM_LIGHT,
                                                               NUM_GROUND))
        for group in self._groups:
            for whole, values in zip(merged, group.values(pose.take(group.episodes)),
                                     strict=True):
                whole[group.episodes] = values
        return merged


def _scaled(noise: StepNoise, scales: FloatArray | None) -> StepNoise:
    """Return the step's sensor noise times (B, 1, 1) robot-model `scales` (None: as drawn)."""
    if scales is None:
        return noise
    return dataclasses.replace(noise, proximity=scales * noise.proximity,
                               light=scales * noise.light, ground=scales * noise.ground)


def _noisy(values: FloatArray, noise: FloatArray) -> FloatArray:
    """Return readings with their noise added, clamped to [0, 1]."""
    return np.clip(values + noise, *READING_BOUNDS)


def trusted_readings(**fields: NDArray) -> SensorReadings:
    """Return a SensorReadings of arrays this package computed, skipping its validation.

    Public input goes through `SensorReadings(...)`, which checks every shape, type and range
    and copies. The sensors build values that hold by construction (clamped readings, ranges
    of pairs within 0.7 m, bearings from arctan2), so the batch path only freezes them.

    Args:
        **fields: every field of `READINGS_FIELDS`, freshly allocated arrays of the right
            dtype and shape, owned by nobody else.

    Returns:
        The readings, with every array made read-only.
    """
    readings = object.__new__(SensorReadings)
    for field in READINGS_FIELDS:
        array = fields[field]
        array.setflags(write=False)
        object.__setattr__(readings, field, array)
    return readings


MissionGroup = tuple[Mission, NDArray[np.intp]]
"""A mission and the (sorted) indices of the episodes of a batch that play it."""


def mission_groups(missions: tuple[Mission, ...]) -> tuple[MissionGroup, ...]:
    """Return each distinct mission with the indices of its episodes, in first-seen order."""
    distinct: list[Mission] = []
    for mission in missions:
        if not any(mission is known or mission == known for known in distinct):
            distinct.append(mission)
    return tuple(
        (known, np.array([b for b, mission in enumerate(missions)
                          if mission is known or mission == known], dtype=np.intp))
        for known in distinct)

