"""Range and bearing: 0.7 m reach, line of sight past peers, 0.85 loss, range and bearing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maple_controller.randomness import Stream, stream_keys, uniform
from maple_sim.arena.mission import load_mission
from maple_sim.placement import initial_poses
from maple_sim.poses import RobotPoses
from maple_sim.sensors.range_and_bearing import RAB_LOSS_PROBABILITY, rab_readings
from maple_sim.sensors.suite import sense
from oracles import sensors


def poses(positions, yaws):
    return RobotPoses(position_m=np.array([positions], dtype=np.float64),
                      yaw_rad=np.array([yaws], dtype=np.float64))


def rab_messages(robots, seeds, step, loss_probability=RAB_LOSS_PROBABILITY):
    """received, range_cm and bearing_rad (B, N, N) of robots in episodes of `seeds`."""
    keys = stream_keys(np.asarray(seeds, dtype=np.uint64)[:, None], Stream.RAB_LOSS,
                       np.arange(robots.yaw_rad.shape[1])[None, :])
    return rab_readings(robots.position_m, np.cos(robots.yaw_rad), np.sin(robots.yaw_rad), keys,
                        step, loss_probability)


def lossless(robots):
    """The messages without loss: who is in reach, at what range and bearing."""
    return rab_messages(robots, range(robots.yaw_rad.shape[0]), 0, loss_probability=0.0)


def test_a_peer_at_0_69_m_is_in_reach_and_one_at_0_71_m_is_not():
    in_reach, range_cm, _ = lossless(poses([[0.0, 0.0], [0.69, 0.0], [-0.71, 0.0]],
                                           [0.0, 0.0, 0.0]))
    assert in_reach[0, 0, 1] and in_reach[0, 1, 0]
    assert not in_reach[0, 0, 2] and not in_reach[0, 2, 0]
    assert range_cm[0, 0, 1] == pytest.approx(62.0)  # 100 * 0.69 - 7
    assert not in_reach[0].diagonal().any()  # nobody hears itself


def test_the_bearing_is_the_sender_s_direction_in_the_receiver_s_frame():
    robots = poses([[0.0, 0.0], [0.0, 0.3], [-0.3, 0.0]], [0.0, math.pi / 2, -math.pi / 2])
    bearing = lossless(robots)[2][0]
    assert bearing[0, 1] == pytest.approx(math.pi / 2)  # receiver 0 faces +x; 1 is on its left
    assert abs(bearing[0, 2]) == pytest.approx(math.pi)  # 2 is behind 0
    assert abs(bearing[1, 0]) == pytest.approx(math.pi)  # 1 faces +y; 0 is behind it
    assert bearing[2, 0] == pytest.approx(math.pi / 2)  # 2 faces -y; 0 is at +x, on its left


def test_a_robot_between_receiver_and_sender_blocks_the_message_both_ways():
    blocked = lossless(poses([[0.0, 0.0], [0.2, 0.0], [0.4, 0.0]], [0.0, 0.0, 0.0]))[0]
    assert not blocked[0, 0, 2] and not blocked[0, 2, 0]
    assert blocked[0, 0, 1] and blocked[0, 1, 2]
    # 4 cm off the line, more than a body radius (3.5 cm): it no longer blocks.
    clear = lossless(poses([[0.0, 0.0], [0.2, 0.04], [0.4, 0.0]], [0.0, 0.0, 0.0]))[0]
    assert clear[0, 0, 2] and clear[0, 2, 0]


def test_about_85_percent_of_messages_are_lost():
    robots = poses([[0.0, 0.0], [0.3, 0.0]], [0.0, 0.0])
    received = np.array([rab_messages(robots, [5], step)[0][0] for step in range(4000)])
    rate = received[:, [0, 1], [1, 0]].mean()  # 8000 messages
    assert rate == pytest.approx(0.15, abs=0.015)  # about 4 standard deviations


def test_loss_is_keyed_by_seed_receiver_step_and_sender():
    robots = poses([[0.0, 0.0], [0.3, 0.0], [0.0, 0.3]], [0.0, 0.0, 0.0])
    for step in range(20):
        received = rab_messages(robots, [8], step)[0][0]
        for i in range(3):
            for j in range(3):
                draw = uniform(8, Stream.RAB_LOSS, i, step, j)
                assert received[i, j] == (i != j and draw >= 0.85)


def test_readings_carry_range_and_bearing_only_for_received_messages():
    mission = load_mission('aggregation')
    placed = initial_poses(mission, [1, 2])
    readings = sense(placed, mission, 7, [1, 2])
    assert readings.rab_received.any()
    in_reach, range_cm, bearing_rad = lossless(placed)
    got = readings.rab_received
    assert not (got & ~in_reach).any()
    np.testing.assert_array_equal(readings.rab_range_cm[got], range_cm[got])
    np.testing.assert_array_equal(readings.rab_bearing_rad[got], bearing_rad[got])
    np.testing.assert_array_equal(readings.rab_range_cm[~got], 0.0)
    np.testing.assert_array_equal(readings.rab_bearing_rad[~got], 0.0)
    np.testing.assert_array_equal(in_reach, in_reach.transpose(0, 2, 1))


def brute_force_reach(position):
    """The oracle's test of every pair: within 0.7 m and no third robot on the line."""
    num_episodes, num_robots = position.shape[:2]
    reach = np.zeros((num_episodes, num_robots, num_robots), dtype=bool)
    for b in range(num_episodes):
        swarm = sensors.swarm_of(position[b], np.zeros(num_robots))
        for i in range(num_robots):
            for j in range(i + 1, num_robots):
                reach[b, i, j] = reach[b, j, i] = bool(
                    np.hypot(*(position[b, j] - position[b, i])) < 0.7
                    and sensors.line_of_sight(swarm, i, j, sensors.NUMPY_SCALARS))
    return reach


def test_without_loss_a_message_arrives_exactly_when_the_pair_is_in_reach_and_in_sight():
    mission = load_mission('aggregation')
    placed = initial_poses(mission, [1, 2, 3, 4])
    crowded = RobotPoses(position_m=placed.position_m * 0.5, yaw_rad=placed.yaw_rad)
    received = lossless(crowded)[0]
    expected = brute_force_reach(crowded.position_m)
    offset = crowded.position_m[:, None] - crowded.position_m[:, :, None]
    within = (np.hypot(offset[..., 0], offset[..., 1]) < 0.7) & ~np.eye(20, dtype=bool)
    assert expected.any() and (within & ~expected).any()  # some pairs in range are blocked
    np.testing.assert_array_equal(received, expected)
