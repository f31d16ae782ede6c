"""The suite gives the per-robot sensor loop's readings (the oracle `oracles.sensors`) bit for bit.

Robot by robot, ray by ray, peer by peer, with the suite's keyed draws, the loop is a faithful
reference, so the ratio bench_sensor_loop.py prints compares two implementations of the same
sensors."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from maple_controller.reference_model import MAX_WHEEL_SPEED_M_S, READINGS_FIELDS, WheelCommand
from maple_sim.arena.mission import load_mission, parse_mission
from maple_sim.sensors.noise import seed_array
from maple_sim.sensors.suite import BatchSensing
from maple_sim.simulation import BatchSimulation
from oracles import sensors as loop

FORAGING = load_mission('foraging')
AGGREGATION = load_mission('aggregation')


def both(mission, seeds, num_robots, maths=None):
    checked = seed_array(seeds)
    missions = (mission,) * len(seeds)
    per_robot = loop.LoopSensing(missions, checked, num_robots, maths or loop.NUMPY_SCALARS)
    return BatchSensing(missions, checked, num_robots), per_robot


def assert_same_readings(mission, seeds, position, yaw, steps):
    suite, per_robot = both(mission, seeds, yaw.shape[1])
    for step in steps:
        fast, slow = suite.sense(position, yaw, step), per_robot.sense(position, yaw, step)
        for field in READINGS_FIELDS:
            assert getattr(fast, field).tobytes() == getattr(slow, field).tobytes(), (step, field)


def cluster_near_the_south_wall(num_episodes, num_robots, seed):
    """Dense, overlapping swarms in a 0.5 m box against the south wall (y = -1.226)."""
    rng = np.random.default_rng(seed)
    position = np.stack([rng.uniform(-0.25, 0.25, (num_episodes, num_robots)),
                         rng.uniform(-1.19, -0.69, (num_episodes, num_robots))], axis=-1)
    return position, rng.uniform(-math.pi, math.pi, (num_episodes, num_robots))


def low_light_and_polygon(shipped_document):
    """Foraging with a low light just outside the south wall, and a black triangle in the nest."""
    document = copy.deepcopy(shipped_document('foraging'))
    document['lights'] = [{'position': [0.1, -1.3, 0.1], 'intensity': 2.0}]
    document['floor']['regions'].append(
        {'shape': 'polygon', 'vertices': [[-0.3, -1.0], [0.3, -1.1], [0.0, -0.7]],
         'color': 'black'})
    return parse_mission(document, 'test.yaml', 'test')


def test_it_gives_the_suites_readings_on_a_simulated_swarm():
    seeds = [3, 11]
    simulation = BatchSimulation()
    readings = simulation.reset(FORAGING, seeds)
    command = WheelCommand.from_wheel_speeds(np.full((2, 20, 2), MAX_WHEEL_SPEED_M_S))
    _, per_robot = both(FORAGING, seeds, 20)
    touching = 0
    for step in range(61):
        if step:
            readings = simulation.step(command)
        if step in (0, 25, 60):
            poses = simulation.poses()
            assert per_robot.sense(poses.position_m, poses.yaw_rad, step).identical_to(readings)
            touching += int((readings.proximity > 0.05).sum())
    assert touching > 0 and readings.rab_received.any()


def test_it_gives_the_suites_readings_in_a_dense_cluster_against_a_wall():
    position, yaw = cluster_near_the_south_wall(2, 10, seed=5)
    assert_same_readings(FORAGING, [1, 2], position, yaw, steps=range(0, 40, 3))
    assert_same_readings(AGGREGATION, [7, 8], position, yaw, steps=range(5))


def test_it_follows_wall_occlusion_and_polygon_floors(shipped_document):
    mission = low_light_and_polygon(shipped_document)
    position, yaw = cluster_near_the_south_wall(2, 10, seed=9)
    world = loop.World.of(mission)
    lamp = world.lamps[0]
    blockers = set()
    for b in range(2):
        swarm = loop.swarm_of(position[b], yaw[b])
        for robot in range(10):
            sight = loop.sight_of(swarm, robot, lamp, loop.NUMPY_SCALARS)
            blockers.add(loop.light_blocker(world, swarm, robot, lamp, sight))
    assert lamp.outside and blockers == {None, 'robot', 'wall'}
    suite, _ = both(mission, [4, 5], 10)
    assert (suite.sense(position, yaw, 0).ground < 0.05).any()  # black: only the triangle
    assert_same_readings(mission, [4, 5], position, yaw, steps=range(3))


def test_the_loop_on_the_math_module_agrees_to_1e_9():
    position, yaw = cluster_near_the_south_wall(2, 10, seed=13)
    suite, on_math = both(FORAGING, [1, 2], 10, loop.MATH_MODULE)
    for step in range(5):
        fast, slow = suite.sense(position, yaw, step), on_math.sense(position, yaw, step)
        np.testing.assert_array_equal(fast.rab_received, slow.rab_received)
        for field in ('proximity', 'light', 'ground', 'rab_range_cm', 'rab_bearing_rad'):
            np.testing.assert_allclose(getattr(slow, field), getattr(fast, field), rtol=0,
                                       atol=1e-9)


def test_it_refuses_a_robot_model_other_than_rm11(shipped_document):
    document = copy.deepcopy(shipped_document('foraging'))
    document['robot_model'] = 'pseudo-reality'
    with pytest.raises(ValueError, match='RM1.1 only'):
        loop.World.of(parse_mission(document, 'test.yaml', 'test'))
