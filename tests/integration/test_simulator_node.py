"""The simulator node serves the batch path's episode: same poses and readings, step by step."""

from __future__ import annotations

from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest

from maple_controller.reference_model import WheelCommand
from maple_sim.arena.mission import load_mission
from maple_sim.simulation import BatchSimulation
from support.design_runs import shortened_mission
from support.ros_processes import in_loopback_namespace, ros_environment

DRIVER = Path(__file__).parents[1] / 'support' / 'scripted_swarm.py'
WHEELS = (0.1, 0.12)

pytestmark = [pytest.mark.graph, pytest.mark.slow]


def batch_episode(mission_path: Path, seed: int) -> tuple[np.ndarray, np.ndarray]:
    mission = load_mission(mission_path)
    simulation = BatchSimulation()
    readings = simulation.reset(mission, [seed])
    command = WheelCommand.from_wheel_speeds(np.tile(WHEELS, (1, mission.num_robots, 1)))
    poses, proximity = [simulation.poses().position_m[0]], [readings.proximity[0, 0]]
    for _ in range(mission.duration_steps):
        readings = simulation.step(command)
        poses.append(simulation.poses().position_m[0])
        proximity.append(readings.proximity[0, 0])
    return np.array(poses), np.array(proximity)


def test_the_graph_episode_equals_the_batch_episode_bit_for_bit(tmp_path):
    mission = shortened_mission(tmp_path, 'foraging', 5.0)
    out = tmp_path / 'graph.npz'
    command = [sys.executable, str(DRIVER), '--mission', str(mission), '--seed', '5', '--out',
               str(out)]
    result = subprocess.run(['timeout', '-k', '5', '180', *in_loopback_namespace(command)],
                            env=ros_environment(), capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    graph = np.load(out)
    poses, proximity = batch_episode(mission, 5)
    assert graph['steps'].tolist() == list(range(len(poses)))
    assert graph['poses'].tobytes() == poses.tobytes()
    assert graph['proximity'][:len(proximity) - 1].tobytes() == proximity[:-1].tobytes()


def test_a_bad_mission_is_one_line_and_a_failure(tmp_path):
    result = subprocess.run(
        [sys.executable, '-m', 'maple_sim.ros.simulator_node', '--ros-args', '-p',
         f'mission:={tmp_path / "absent.yaml"}'], env=ros_environment(), capture_output=True,
        text=True, timeout=60)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and 'absent.yaml' in result.stderr
