"""Physics of one episode: wheels drive the bodies, walls and peers stop them, all repeatably."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maple_sim.arena.mission import load_mission
from maple_sim.physics.epuck import body_velocity, EPUCK_RADIUS_M, MAX_WHEEL_SPEED_M_S
from maple_sim.physics.space import EpisodeSpace
from maple_sim.placement import initial_poses

ARENA = load_mission('aggregation').arena
V = MAX_WHEEL_SPEED_M_S


def run(space, wheel_speeds, steps):
    for _ in range(steps):
        space.step(np.asarray(wheel_speeds, dtype=np.float64))
    return space.poses()


def test_body_velocity_turns_wheel_speeds_into_arena_velocities():
    linear, angular = body_velocity(np.array([[0.1, 0.1], [-0.053, 0.053]]),
                                    np.array([math.pi / 2, 0.0]))
    np.testing.assert_allclose(linear, [[0.0, 0.1], [0.0, 0.0]], atol=1e-15)
    np.testing.assert_allclose(angular, [0.0, 2.0])


def test_a_robot_with_equal_wheels_drives_straight_at_wheel_speed():
    space = EpisodeSpace(ARENA, np.array([[0.0, 0.0]]), np.array([math.pi / 4]))
    position, yaw = run(space, [[V, V]], 10)  # 1 s
    travelled = np.linalg.norm(position[0])
    assert travelled == pytest.approx(V * 1.0, rel=0.03)  # less only by the acceleration
    assert math.atan2(position[0, 1], position[0, 0]) == pytest.approx(math.pi / 4, abs=1e-9)
    assert yaw[0] == pytest.approx(math.pi / 4, abs=1e-9)


def test_a_robot_with_opposite_wheels_turns_on_the_spot():
    space = EpisodeSpace(ARENA, np.array([[0.3, 0.2]]), np.array([0.0]))
    position, yaw = run(space, [[-0.0265, 0.0265]], 10)  # 1 rad/s for 1 s
    np.testing.assert_allclose(position[0], [0.3, 0.2], atol=1e-9)
    assert yaw[0] == pytest.approx(1.0, rel=0.03)


def test_a_wall_stops_a_robot_driving_into_it():
    start = np.array([[1.0, 0.0]])
    space = EpisodeSpace(ARENA, start, np.array([0.0]))
    position, _ = run(space, [[V, V]], 30)  # 3 s, enough for 0.36 m
    face = ARENA.inner_boundary.apothem_m
    assert position[0, 0] == pytest.approx(face - EPUCK_RADIUS_M, abs=2e-3)
    assert position[0, 0] < face - EPUCK_RADIUS_M + 2e-3


def test_two_robots_driving_head_on_do_not_pass_through_each_other():
    space = EpisodeSpace(ARENA, np.array([[-0.2, 0.0], [0.2, 0.0]]), np.array([0.0, math.pi]))
    position, _ = run(space, [[V, V], [V, V]], 30)
    gap = np.linalg.norm(position[0] - position[1])
    assert gap == pytest.approx(2 * EPUCK_RADIUS_M, abs=2e-3)


def test_poses_map_every_body_by_id_whatever_chipmunk_s_order():
    mission = load_mission('foraging')
    poses = initial_poses(mission, [5])
    space = EpisodeSpace(mission.arena, poses.position_m[0], poses.yaw_rad[0])
    position, yaw = space.poses()
    np.testing.assert_array_equal(position, poses.position_m[0])
    np.testing.assert_allclose(yaw, poses.yaw_rad[0], atol=1e-12)
    run(space, np.tile([[0.05, 0.1]], (20, 1)), 3)
    position, _ = space.poses()
    expected = np.array([tuple(body.position) for body, _ in space.robots])
    np.testing.assert_array_equal(position, expected)
    assert space.robot_poses().position_m.shape == (1, 20, 2)


def test_the_same_inputs_give_the_same_poses_bit_for_bit():
    mission = load_mission('aggregation')
    poses = initial_poses(mission, [11])
    wheels = np.linspace(-V, V, 40).reshape(20, 2)
    results = []
    for _ in range(2):
        space = EpisodeSpace(mission.arena, poses.position_m[0], poses.yaw_rad[0], substeps=2)
        results.append(run(space, wheels, 10))
    for first, second in zip(*results, strict=True):
        assert first.tobytes() == second.tobytes()


def plain_pymunk_step(space, wheel_speeds):
    """One control step as a plain pymunk program makes it: attributes, then Space.step."""
    linear, angular = body_velocity(wheel_speeds, plain_pymunk_poses(space)[1])
    for (_, control), velocity, turn in zip(space.robots, linear, angular, strict=True):
        control.velocity = float(velocity[0]), float(velocity[1])
        control.angular_velocity = float(turn)
    for _ in range(space.substeps):
        space.space.step(0.1 / space.substeps)
    return plain_pymunk_poses(space)


def plain_pymunk_poses(space):
    """Every e-puck's centre and its angle wrapped into [-pi, pi), read body by body."""
    position = np.array([tuple(body.position) for body, _ in space.robots])
    angle = np.array([body.angle for body, _ in space.robots])
    return position, np.remainder(angle + np.pi, 2.0 * np.pi) - np.pi


@pytest.mark.parametrize('substeps', [1, 3, 10])
def test_a_control_step_computes_the_bits_of_a_plain_pymunk_program(substeps):
    """The compiled write, sub-steps and read (`physics.native`) are pymunk's own, bit for bit."""
    mission = load_mission('foraging')
    poses = initial_poses(mission, [3])
    ours, plain = (EpisodeSpace(mission.arena, poses.position_m[0], poses.yaw_rad[0],
                                substeps=substeps) for _ in range(2))
    wheels = np.tile([[V, 0.8 * V]], (20, 1))  # a slow curve: many robots meet a wall
    for _ in range(80):
        ours.step(wheels)
        position, yaw = plain_pymunk_step(plain, wheels)
        assert ours.poses()[0].tobytes() == position.tobytes()
        assert ours.poses()[1].tobytes() == yaw.tobytes()
    at_wall = mission.arena.inner_boundary.apothem_m - 1.5 * EPUCK_RADIUS_M
    assert np.linalg.norm(ours.poses()[0], axis=1).max() > at_wall  # contacts were stepped
