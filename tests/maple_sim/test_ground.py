"""The ground sensor: the floor's grayscale under 3 points 3 cm ahead, plus noise."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maple_sim.arena.mission import load_mission
from maple_sim.poses import RobotPoses
from maple_sim.sensors.ground import ground_points_m, ground_readings
from maple_sim.sensors.suite import sense

AGGREGATION = load_mission('aggregation')
FORAGING = load_mission('foraging')
GRAY = 127 / 255


def poses(positions, yaws):
    return RobotPoses(position_m=np.array([positions], dtype=np.float64),
                      yaw_rad=np.array([yaws], dtype=np.float64))


def ground_values(robots, mission):
    return ground_readings(robots.position_m, np.cos(robots.yaw_rad), np.sin(robots.yaw_rad),
                           mission)


def test_the_three_points_sit_3_cm_ahead_at_minus_0_9_0_and_plus_0_9_cm_to_the_left():
    robot = poses([[0.1, 0.2]], [math.pi / 2])
    points = ground_points_m(robot.position_m, np.cos(robot.yaw_rad), np.sin(robot.yaw_rad))[0, 0]
    np.testing.assert_allclose(points, [[0.109, 0.23], [0.1, 0.23], [0.091, 0.23]], atol=1e-15)


def test_black_gray_and_white_floors_read_0_0_498_and_1():
    # Over the black spot at (0.5, 0), on the gray floor, and in the white nest (y < -0.6).
    values = ground_values(poses([[0.5, 0.0], [0.0, 0.6], [0.0, -0.9]], [0.0, 1.0, 2.0]),
                           AGGREGATION)
    np.testing.assert_array_equal(values[0, 0], 0.0)
    np.testing.assert_array_equal(values[0, 1], GRAY)
    nest = ground_values(poses([[0.0, -0.9]], [2.0]), FORAGING)
    np.testing.assert_array_equal(nest[0, 0], 1.0)
    assert GRAY == pytest.approx(0.498, abs=1e-3)


def test_a_robot_on_the_border_of_a_spot_reads_black_under_one_point_only():
    # Facing +y at x = 0.199, the right-hand point (x = 0.208) is inside the spot of radius 0.3
    # centred at (0.5, 0); the middle (0.199) and left (0.190) points are just outside.
    values = ground_values(poses([[0.199, -0.03]], [math.pi / 2]), AGGREGATION)
    np.testing.assert_array_equal(values[0, 0], [0.0, GRAY, GRAY])


def test_noisy_ground_readings_stay_within_0_05_and_in_0_1():
    robots = poses([[0.5, 0.0], [0.0, 0.6]], [0.0, 0.0])
    black, gray = [], []
    for step in range(400):
        ground = sense(robots, AGGREGATION, step, [9]).ground[0]
        black.append(ground[0])
        gray.append(ground[1])
    black, gray = np.array(black), np.array(gray)
    assert ((black >= 0.0) & (black < 0.05)).all()
    assert (np.abs(gray - GRAY) <= 0.05).all()
    # On black, half the noise is clamped to 0; a reading is below 0.03 with probability 0.8.
    assert np.mean(black < 0.03) == pytest.approx(0.8, abs=0.04)
