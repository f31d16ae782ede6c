"""Range and bearing: 0.7 m reach, line of sight past peers, 0.85 loss, range and bearing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maple_controller.randomness import Stream, uniform
from maple_sim.arena.geometry import ray_circle_distances
from maple_sim.arena.mission import load_mission
from maple_sim.physics.epuck import EPUCK_RADIUS_M
from maple_sim.placement import initial_poses
from maple_sim.poses import RobotPoses
from maple_sim.sensors.range_and_bearing import in_sight, rab_geometry, rab_messages
from maple_sim.sensors.suite import sense


def poses(positions, yaws):
    return RobotPoses(position_m=np.array([positions], dtype=np.float64),
                      yaw_rad=np.array([yaws], dtype=np.float64))


def seeds(*values):
    return np.array(values, dtype=np.uint64)


def test_a_peer_at_0_69_m_is_in_reach_and_one_at_0_71_m_is_not():
    geometry = rab_geometry(poses([[0.0, 0.0], [0.69, 0.0], [-0.71, 0.0]], [0.0, 0.0, 0.0]))
    assert geometry.in_reach[0, 0, 1] and geometry.in_reach[0, 1, 0]
    assert not geometry.in_reach[0, 0, 2] and not geometry.in_reach[0, 2, 0]
    assert geometry.range_cm[0, 0, 1] == pytest.approx(62.0)  # 100 * 0.69 - 7
    assert not geometry.in_reach[0].diagonal().any()  # nobody hears itself


def test_the_bearing_is_the_sender_s_direction_in_the_receiver_s_frame():
    robots = poses([[0.0, 0.0], [0.0, 0.3], [-0.3, 0.0]], [0.0, math.pi / 2, -math.pi / 2])
    bearing = rab_geometry(robots).bearing_rad[0]
    assert bearing[0, 1] == pytest.approx(math.pi / 2)  # receiver 0 faces +x; 1 is on its left
    assert abs(bearing[0, 2]) == pytest.approx(math.pi)  # 2 is behind 0
    assert abs(bearing[1, 0]) == pytest.approx(math.pi)  # 1 faces +y; 0 is behind it
    assert bearing[2, 0] == pytest.approx(math.pi / 2)  # 2 faces -y; 0 is at +x, on its left


def test_a_robot_between_receiver_and_sender_blocks_the_message_both_ways():
    blocked = rab_geometry(poses([[0.0, 0.0], [0.2, 0.0], [0.4, 0.0]], [0.0, 0.0, 0.0]))
    assert not blocked.in_reach[0, 0, 2] and not blocked.in_reach[0, 2, 0]
    assert blocked.in_reach[0, 0, 1] and blocked.in_reach[0, 1, 2]
    # 4 cm off the line, more than a body radius (3.5 cm): it no longer blocks.
    clear = rab_geometry(poses([[0.0, 0.0], [0.2, 0.04], [0.4, 0.0]], [0.0, 0.0, 0.0]))
    assert clear.in_reach[0, 0, 2] and clear.in_reach[0, 2, 0]


def test_about_85_percent_of_messages_are_lost():
    robots = poses([[0.0, 0.0], [0.3, 0.0]], [0.0, 0.0])
    received = np.array([rab_messages(robots, seeds(5), step)[0][0] for step in range(4000)])
    rate = received[:, [0, 1], [1, 0]].mean()  # 8000 messages
    assert rate == pytest.approx(0.15, abs=0.015)  # about 4 standard deviations


def test_loss_is_keyed_by_seed_receiver_step_and_sender():
    robots = poses([[0.0, 0.0], [0.3, 0.0], [0.0, 0.3]], [0.0, 0.0, 0.0])
    for step in range(20):
        received = rab_messages(robots, seeds(8), step)[0][0]
        for i in range(3):
            for j in range(3):
                draw = uniform(8, Stream.RAB_LOSS, i, step, j)
                assert received[i, j] == (i != j and draw >= 0.85)


def test_readings_carry_range_and_bearing_only_for_received_messages():
    mission = load_mission('aggregation')
    placed = initial_poses(mission, [1, 2])
    readings = sense(placed, mission, 7, [1, 2])
    assert readings.rab_received.any()
    geometry = rab_geometry(placed)
    got = readings.rab_received
    assert not (got & ~geometry.in_reach).any()
    np.testing.assert_array_equal(readings.rab_range_cm[got], geometry.range_cm[got])
    np.testing.assert_array_equal(readings.rab_range_cm[~got], 0.0)
    np.testing.assert_array_equal(readings.rab_bearing_rad[~got], 0.0)
    np.testing.assert_array_equal(geometry.in_reach, geometry.in_reach.transpose(0, 2, 1))


def brute_force_sight(position):
    num = position.shape[1]
    offset = position[:, None, :, :] - position[:, :, None, :]
    distance = np.hypot(offset[..., 0], offset[..., 1])
    direction = offset / np.where(distance > 0, distance, 1.0)[..., None]
    entry = ray_circle_distances(position[:, :, None, None, :], direction[:, :, :, None, :],
                                 position[:, None, None, :, :], EPUCK_RADIUS_M)  # [b,i,j,k]
    k = np.arange(num)
    third = (k[:, None, None] != k) & (k[None, :, None] != k)
    return ~(third & (entry <= distance[..., None])).any(axis=-1)


def test_testing_only_nearby_blockers_equals_testing_every_robot():
    mission = load_mission('aggregation')
    placed = initial_poses(mission, [1, 2, 3, 4]).position_m * 0.5  # crowded: many blockers
    every_pair = ~np.eye(20, dtype=bool)[None].repeat(4, axis=0)
    sight = in_sight(placed, every_pair)
    assert not sight.all()
    np.testing.assert_array_equal(sight, brute_force_sight(placed))
