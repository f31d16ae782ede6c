"""The lab tracker publishes the virtual sensors' readings at tracked poses, and the tracker
scores its poses live: a real `lab_tracker` and `tracker` around a stand-in lab."""

from __future__ import annotations

import json
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest

from maple_sim.arena.mission import load_mission
from maple_tracking.objectives import objective_for
from maple_tracking.score_keeper import ScoreKeeper
from maple_tracking.virtual_sensors import VirtualSensors
from support.repository import WORKSPACE
from support.ros_processes import in_loopback_namespace, ros_environment

DRIVER = Path(__file__).parents[1] / 'support' / 'lab_tracker_driver.py'
SEED, LOSE, LOSE_AT = 5, 3, 8

pytestmark = [pytest.mark.graph, pytest.mark.slow]


def short_mission(tmp_path: Path) -> Path:
    """Aggregation with six robots for 2 s (20 steps)."""
    text = (Path(__file__).parents[2] / 'src' / 'maple_sim' / 'maple_sim' / 'missions'
            / 'aggregation.yaml').read_text()
    path = tmp_path / 'short.yaml'
    path.write_text(text.replace('count: 20', 'count: 6').replace('duration_s: 120',
                                                                  'duration_s: 2'))
    return path


def drive(tmp_path: Path, tracking: str) -> tuple[Path, dict]:
    mission, out = short_mission(tmp_path), tmp_path / 'result.json'
    marker_map = tmp_path / 'markers.yaml'
    # the driver's marker_of: robot r wears marker (3r + 2) % 8
    marker_map.write_text(''.join(f'epuck_{r + 1:02d}: {(3 * r + 2) % 8}\n' for r in range(6)))
    command = [sys.executable, str(DRIVER), '--mission', str(mission), '--tracking', tracking,
               '--marker-map', str(marker_map), '--seed', str(SEED), '--lose', str(LOSE),
               '--lose-at', str(LOSE_AT), '--out', str(out)]
    result = subprocess.run(['timeout', '-k', '5', '150', *in_loopback_namespace(command)],
                            env=ros_environment(), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return mission, json.loads(out.read_text())


@pytest.mark.parametrize('tracking', ['vrpn', 'markers'])
def test_the_published_readings_are_the_virtual_sensors_and_the_tracker_scores_live(
        tmp_path, tracking):
    mission_path, result = drive(tmp_path, tracking)
    assert result['lab_returncode'] == 0, result['lab_output']
    mission = load_mission(mission_path)
    steps = mission.duration_steps
    readings = {tuple(map(int, key.split())): value for key, value in result['readings'].items()}
    tracked_at = [[(robot, step) in readings for robot in range(6)] for step in range(steps + 1)]
    # A robot whose pose stops coming is lost for good; the others are tracked, but on a busy
    # machine a stand-in that pauses for two control periods loses everyone for a step or two.
    assert not any(tracked_at[step][LOSE] for step in range(LOSE_AT + 4, steps + 1))
    assert sum(tracked_at[step][LOSE] for step in range(LOSE_AT)) >= LOSE_AT // 2
    others = [r for r in range(6) if r != LOSE]
    assert sum(all(tracked_at[step][r] for r in others) for step in range(steps + 1)) >= steps // 2
    assert 'epuck_04 is lost' in result['lab_output']
    sensors = VirtualSensors(mission, SEED)
    heard_any = False
    for step, tracked in enumerate(tracked_at):
        expected = sensors.readings(result['positions'], result['yaws'], tracked, step)
        for robot in np.flatnonzero(tracked):
            got = readings[(int(robot), step)]
            received = np.array(got['received'])
            assert np.array_equal(received, expected.rab_received[robot]), (step, robot)
            assert np.array_equal(np.array(got['range_cm'])[received],
                                  expected.rab_range_cm[robot][received])
            assert np.array_equal(np.array(got['bearing_rad'])[received],
                                  expected.rab_bearing_rad[robot][received])
            assert np.array_equal(got['ground'], expected.ground[robot])
            heard_any |= bool(received.any())
    assert heard_any
    keeper = ScoreKeeper(objective_for(mission), mission.num_robots, steps)
    for step in range(steps + 1):
        keeper.observe(step, np.array(result['positions']))
    assert len(result['scores']) == 1 + steps
    assert result['scores'][-1] == keeper.score > 0
    assert result['tracker_returncode'] == 0, result['tracker_output']


def test_a_missing_marker_map_is_one_line_and_exit_status_2(tmp_path):
    result = subprocess.run(
        [str(WORKSPACE / 'bin' / 'ros2'), 'run', 'maple_tracking', 'lab_tracker', '--ros-args',
         '-p', f'mission:={short_mission(tmp_path)}', '-p',
         'robots:=a,b,c,d,e,f', '-p', 'tracking:=markers', '-p',
         f'marker_map:={tmp_path / "nowhere.yaml"}'],
        env=ros_environment(), capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and 'nowhere.yaml' in lines[0]
