"""Virtual sensors from tracked poses read what the simulator's robots read at those poses."""

from __future__ import annotations

import numpy as np
import pytest

from maple_controller.reference_model import WheelCommand
from maple_sim.arena.mission import load_mission
from maple_sim.simulation import BatchSimulation
from maple_tracking.virtual_sensors import VirtualSensors


@pytest.fixture(scope='module')
def simulated():
    mission = load_mission('aggregation')
    simulation = BatchSimulation(substeps=2)
    readings = [simulation.reset(mission, [7])]
    poses = [simulation.poses()]
    turn = WheelCommand.from_wheel_speeds(np.tile([[[0.05, 0.1]]], (1, mission.num_robots, 1)))
    for _ in range(3):
        readings.append(simulation.step(turn))
        poses.append(simulation.poses())
    return mission, readings, poses


def test_tracked_poses_give_the_simulators_range_and_bearing_and_ground(simulated):
    mission, readings, poses = simulated
    sensors = VirtualSensors(mission, seed=7)
    for step, (sensed, pose) in enumerate(zip(readings, poses, strict=True)):
        virtual = sensors.readings(pose.position_m[0], pose.yaw_rad[0],
                                   [True] * mission.num_robots, step)
        assert np.array_equal(virtual.rab_received, sensed.rab_received[0])
        assert np.array_equal(virtual.rab_range_cm, sensed.rab_range_cm[0])
        assert np.array_equal(virtual.rab_bearing_rad, sensed.rab_bearing_rad[0])
        assert np.array_equal(virtual.ground, sensed.ground[0])
    assert readings[-1].rab_received.any()


def test_a_lost_robot_neither_sends_nor_receives_and_the_others_keep_their_draws(simulated):
    mission, readings, poses = simulated
    sensors = VirtualSensors(mission, seed=7)
    pose, sensed = poses[3], readings[3]
    heard = np.flatnonzero(sensed.rab_received[0].any(axis=1))
    lost = int(heard[0])
    tracked = [robot != lost for robot in range(mission.num_robots)]
    virtual = sensors.readings(pose.position_m[0], pose.yaw_rad[0], tracked, 3)
    assert not virtual.rab_received[lost].any() and not virtual.rab_received[:, lost].any()
    others = np.array(tracked)
    expected = sensed.rab_received[0].copy()
    expected[:, lost] = False
    # a lost robot no longer blocks anyone's line of sight, so others may hear more, never less
    assert (virtual.rab_received[others] >= expected[others]).all()
    same = expected & virtual.rab_received
    assert np.array_equal(virtual.rab_range_cm[same], sensed.rab_range_cm[0][same])


def test_the_draws_are_a_function_of_the_seed():
    mission = load_mission('aggregation')
    simulation = BatchSimulation(substeps=2)
    simulation.reset(mission, [1])
    pose = simulation.poses()
    positions = pose.position_m[0] * 0.05  # everyone within range of everyone
    args = (positions, pose.yaw_rad[0], [True] * mission.num_robots, 4)
    first = VirtualSensors(mission, 1).readings(*args)
    assert np.array_equal(first.rab_received, VirtualSensors(mission, 1).readings(*args)
                          .rab_received)
    assert not np.array_equal(first.rab_received, VirtualSensors(mission, 2).readings(*args)
                              .rab_received)
