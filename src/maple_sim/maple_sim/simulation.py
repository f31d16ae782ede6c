"""`BatchSimulation`: B episodes of the arena stepped together, wheels in, RM1.1 readings out.

The VMAS `Environment` / Gymnasium `VectorEnv` analogue, without autoreset (LAYOUT.md). Each
episode owns its pymunk Space, its seed keys every random draw, and the sensors are
element-wise over (B, N), so an episode's readings and poses are the same, bit for bit,
whatever batch it runs in. The spaces are read and written together (`SpaceBatch`) and the
batch is sensed in one pass (`BatchSensing`), so the cost beyond pymunk's own stepping is a
few numpy calls per step, not a few per episode.

Arenas do not share a Space: at an offset (even a power of two) Chipmunk's absolute
coordinates round differently from step 0; at one origin with collision filters the episodes
stay identical but the shared broad phase is slower than one Space each
(`bench/bench_shared_space.py`).

A control step t: the readings of step t are out; `step` applies the command answering them
with the wheel noise of step t, advances the physics by 0.1 s and returns the readings of
step t + 1.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from maple_controller.reference_model import SensorReadings, WheelCommand
from maple_controller.validation import ReadingsError
from maple_sim.arena.mission import Mission
from maple_sim.physics.batch import SpaceBatch
from maple_sim.physics.chipmunk import ChipmunkSettings, REFERENCE_CHIPMUNK
from maple_sim.physics.epuck import body_velocity
from maple_sim.physics.space import DEFAULT_SUBSTEPS, EpisodeSpace
from maple_sim.placement import initial_poses
from maple_sim.poses import RobotPoses
from maple_sim.robot_model import WheelResponse
from maple_sim.sensors.noise import seed_array
from maple_sim.sensors.suite import BatchSensing, mission_groups


class BatchSimulation:
    """B episodes of N robots each, possibly of different missions and always of own seeds.

    Args:
        substeps: physics sub-steps per 0.1 s control step (10, as the reference, by default).
        chipmunk: Chipmunk's settings of every episode's Space (the reference's by default).

    Raises:
        ValueError: on a sub-step count that is not an integer >= 1.
        TypeError: on `chipmunk` that is not a `ChipmunkSettings`.
    """

    def __init__(self, substeps: int = DEFAULT_SUBSTEPS,
                 chipmunk: ChipmunkSettings = REFERENCE_CHIPMUNK) -> None:
        if isinstance(substeps, bool) or int(substeps) != substeps or substeps < 1:
            raise ValueError(f'substeps must be an integer >= 1, got {substeps!r}')
        if not isinstance(chipmunk, ChipmunkSettings):
            raise TypeError(f'chipmunk must be a ChipmunkSettings, got {chipmunk!r}')
        self.substeps = int(substeps)
        self.chipmunk = chipmunk
        self._sensing: BatchSensing | None = None
        self._physics: SpaceBatch | None = None
        self._wheels: WheelResponse | None = None
        self._missions: tuple[Mission, ...] = ()
        self._seeds = np.zeros(0, dtype=np.uint64)
        self._spaces: tuple[EpisodeSpace, ...] = ()
        self._poses: RobotPoses | None = None
        self._step = 0

    @property
    def step_index(self) -> int:
        """The control step whose readings were returned last (0 right after `reset`)."""
        return self._step

    @property
    def num_episodes(self) -> int:
        """B, the number of episodes since the last `reset`."""
        return len(self._spaces)

    @property
    def num_robots(self) -> int:
        """N, the robots per episode (0 before `reset`)."""
        return self._missions[0].num_robots if self._missions else 0

    @property
    def missions(self) -> tuple[Mission, ...]:
        """(B,) the mission of each episode."""
        return self._missions

    @property
    def seeds(self) -> NDArray[np.uint64]:
        """(B,) uint64, the seed of each episode (a copy)."""
        return self._seeds.copy()

    def reset(self, missions: Mission | Sequence[Mission],
              seeds: Sequence[int] | NDArray[np.integer]) -> SensorReadings:
        """Start B new episodes: place the swarms, build their spaces, sense step 0.

        Args:
            missions: one mission for every episode, or (B,) missions, all with the same N.
            seeds: (B,) episode seeds, integers in [0, 2**64 - 1].

        Returns:
            The readings of step 0, (B, N, ...).

        Raises:
            SeedError: on a bad seed.
            ValueError: on no episodes, a mission count that is not B, or missions whose
                robot counts differ.
            PlacementError: if a swarm cannot be placed.
        """
        checked = seed_array(seeds)
        episode_missions = _episode_missions(missions, checked.shape[0])
        num_robots = episode_missions[0].num_robots
        position = np.zeros((checked.shape[0], num_robots, 2))
        yaw = np.zeros((checked.shape[0], num_robots))
        for mission, episodes in mission_groups(episode_missions):
            placed = initial_poses(mission, checked[episodes])
            position[episodes], yaw[episodes] = placed.position_m, placed.yaw_rad
        self._spaces = tuple(
            EpisodeSpace(mission.arena, position[b], yaw[b], self.substeps, self.chipmunk)
            for b, mission in enumerate(episode_missions))
        self._physics = SpaceBatch(self._spaces)
        self._sensing = BatchSensing(episode_missions, checked, num_robots)
        self._wheels = WheelResponse.of(tuple(mission.robot_model for mission in episode_missions))
        self._missions, self._seeds = episode_missions, checked
        self._step = 0
        self._poses = self._gather_poses()
        return self._sense()

    def step(self, command: WheelCommand) -> SensorReadings:
        """Drive every robot for one control step and sense the next one.

        Args:
            command: (B, N) wheel command answering the readings of `step_index`.

        Returns:
            The readings of step `step_index` + 1, (B, N, ...).

        Raises:
            RuntimeError: before the first `reset`.
            ValueError: on a command whose shape is not (B, N).
        """
        self._check_started()
        expected = (self.num_episodes, self.num_robots)
        if command.linear_m_s.shape != expected:
            raise ValueError(f'expected a wheel command shaped {expected}, got '
                             f'{command.linear_m_s.shape}')
        assert self._sensing is not None and self._physics is not None
        assert self._poses is not None
        factors = self._sensing.keys.wheel_factors(self._step)
        if self._wheels is not None:
            factors = self._wheels.factors(factors)
        speeds = command.wheel_speeds() * factors
        linear, angular = body_velocity(speeds, self._poses.yaw_rad)
        self._physics.drive(linear, angular)
        self._step += 1
        self._poses = self._gather_poses()
        return self._sense()

    def poses(self) -> RobotPoses:
        """Return the current poses, position_m (B, N, 2) metres and yaw_rad (B, N) radians.

        Raises:
            RuntimeError: before the first `reset`.
        """
        self._check_started()
        assert self._poses is not None
        return self._poses

    def _check_started(self) -> None:
        if self._poses is None:
            raise RuntimeError('BatchSimulation: call reset(missions, seeds) before stepping')

    def _gather_poses(self) -> RobotPoses:
        assert self._physics is not None
        position, yaw = self._physics.pose_arrays()
        return trusted_poses(position, yaw)

    def _sense(self) -> SensorReadings:
        assert self._sensing is not None and self._poses is not None
        return self._sensing.sense(self._poses.position_m, self._poses.yaw_rad, self._step)


def trusted_poses(position_m: NDArray[np.float64], yaw_rad: NDArray[np.float64]
                  ) -> RobotPoses:
    """Return RobotPoses of arrays read from the physics, checking only that they are finite.

    The yaws are wrapped into [-pi, pi) by construction; a non-finite value means the physics
    broke, and is reported as `RobotPoses` would.

    Args:
        position_m: (B, N, 2) float64 centres, metres, freshly allocated.
        yaw_rad: (B, N) float64 headings, radians, freshly allocated.

    Returns:
        The poses, with both arrays made read-only.

    Raises:
        ReadingsError: on a non-finite position or heading.
    """
    if not (np.isfinite(position_m).all() and np.isfinite(yaw_rad).all()):
        raise ReadingsError('position_m: every position must be finite')
    poses = object.__new__(RobotPoses)
    for field, array in (('position_m', position_m), ('yaw_rad', yaw_rad)):
        array.setflags(write=False)
        object.__setattr__(poses, field, array)
    return poses


def _episode_missions(missions: Mission | Sequence[Mission], num_episodes: int
                      ) -> tuple[Mission, ...]:
    """Return (B,) missions, checking their number and their common robot count."""
    if num_episodes == 0:
        raise ValueError('reset needs at least one seed (one episode)')
    listed = (missions,) * num_episodes if isinstance(missions, Mission) else tuple(missions)
    if len(listed) != num_episodes:
        raise ValueError(f'expected one mission or {num_episodes} missions (one per seed), '
                         f'got {len(listed)}')
    counts = sorted({mission.num_robots for mission in listed})
    if len(counts) > 1:
        raise ValueError(f'the missions of one batch must have the same robot count, got '
                         f'{counts}')
    return listed
