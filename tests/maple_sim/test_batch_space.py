"""SpaceBatch: B episode spaces read and written together do what each does alone."""

from __future__ import annotations

import numpy as np
import pytest

from maple_controller.randomness import Stream, uniform
from maple_sim.arena.mission import load_mission
from maple_sim.physics.batch import SpaceBatch
from maple_sim.physics.epuck import body_velocity, MAX_WHEEL_SPEED_M_S
from maple_sim.physics.space import EpisodeSpace
from maple_sim.placement import initial_poses

MISSION = load_mission('foraging')


def spaces(seeds):
    placed = initial_poses(MISSION, seeds)
    return [EpisodeSpace(MISSION.arena, placed.position_m[b], placed.yaw_rad[b])
            for b in range(len(seeds))]


def wheel_speeds(seeds, step):
    draw = uniform(np.asarray(seeds, dtype=np.uint64)[:, None, None], Stream.EVOLUTION,
                   np.arange(20)[None, :, None], step // 5, np.arange(2))
    return MAX_WHEEL_SPEED_M_S * (2.0 * draw - 1.0)


def test_a_space_batch_steps_every_episode_as_its_own_space_does_bit_for_bit():
    seeds = [3, 4, 5]
    batch, alone = SpaceBatch(spaces(seeds)), spaces(seeds)
    for step in range(120):
        speeds = wheel_speeds(seeds, step)
        batch.drive(*body_velocity(speeds, batch.pose_arrays()[1]))
        for b, space in enumerate(alone):
            space.step(speeds[b])
        position, yaw = batch.pose_arrays()
        for b, space in enumerate(alone):
            assert position[b].tobytes() == space.poses()[0].tobytes(), f'step {step}'
            assert yaw[b].tobytes() == space.poses()[1].tobytes(), f'step {step}'


def test_the_poses_of_a_space_batch_are_read_only_and_replaced_by_the_next_step():
    batch = SpaceBatch(spaces([1, 2]))
    position, yaw = batch.pose_arrays()
    assert not position.flags.writeable and not yaw.flags.writeable
    before = position.copy()
    batch.drive(np.full((2, 20, 2), 0.05), np.zeros((2, 20)))
    np.testing.assert_array_equal(position, before)
    assert not np.array_equal(batch.pose_arrays()[0], before)


def test_a_space_batch_needs_episodes_of_one_robot_count():
    few = EpisodeSpace(MISSION.arena, np.zeros((1, 2)), np.zeros(1))
    with pytest.raises(ValueError, match='one robot count'):
        SpaceBatch([spaces([1])[0], few])
    with pytest.raises(ValueError, match='one robot count'):
        SpaceBatch([])


def test_an_episode_space_rereads_bodies_moved_directly():
    space = spaces([1])[0]
    body, _ = space.robots[0]
    body.position = 0.25, -0.5
    np.testing.assert_array_equal(space.poses()[0][0], [0.25, -0.5])


def test_an_episode_of_a_space_batch_reads_the_poses_the_batch_stepped_it_to():
    episodes = spaces([1, 2])
    batch = SpaceBatch(episodes)
    batch.drive(np.full((2, 20, 2), 0.05), np.zeros((2, 20)))
    for b, episode in enumerate(episodes):
        assert episode.poses()[0].tobytes() == batch.pose_arrays()[0][b].tobytes()
