"""`deploy` runs a lab trial end to end around a stand-in lab of six robots: it names what
each robot runs, starts the lab computer's nodes, records the trial with its score, and stops
every robot's wheels at the end and on Ctrl-C."""

from __future__ import annotations

import json
from pathlib import Path
import subprocess
import sys

import pytest

from maple_design.recording.mcap_reading import read_recording
from support.lab_tracker_driver import NAMES
from support.ros_processes import in_loopback_namespace, ros_environment

DRIVER = Path(__file__).parents[1] / 'support' / 'deploy_driver.py'
STEPS = 20

pytestmark = [pytest.mark.graph, pytest.mark.slow]


def six_robot_mission(tmp_path: Path) -> Path:
    """Aggregation with six robots for 2 s (20 steps)."""
    text = (Path(__file__).parents[2] / 'src' / 'maple_sim' / 'maple_sim' / 'missions'
            / 'aggregation.yaml').read_text()
    path = tmp_path / 'six.yaml'
    path.write_text(text.replace('count: 20', 'count: 6').replace('duration_s: 120',
                                                                  f'duration_s: {STEPS / 10}'))
    return path


def trial(tmp_path: Path, *extra: str) -> dict:
    out = tmp_path / 'result.json'
    command = [sys.executable, str(DRIVER), '--mission', str(six_robot_mission(tmp_path)),
               '--record', str(tmp_path / 'trial'), '--out', str(out), *extra]
    result = subprocess.run(['timeout', '-k', '5', '200', *in_loopback_namespace(command)],
                            env=ros_environment(), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return json.loads(out.read_text())


def assert_every_wheel_stopped_after(result: dict, last_clock_at: float) -> None:
    for name in NAMES:
        after = [twist for twist in result['twists'][name] if twist[0] >= last_clock_at]
        assert len(after) >= 10, (name, result['twists'][name][-3:])  # 1 s of stops, 50 ms
        assert all(linear == 0.0 and angular == 0.0 for _, linear, angular in after)


def test_a_trial_runs_to_its_end_is_recorded_with_its_score_and_every_wheel_stops(tmp_path):
    result = trial(tmp_path)
    assert result['returncode'] == 0, result['stderr']
    lines = result['stdout'].splitlines()
    for robot, name in enumerate(NAMES):
        assert f'# {name} (contract robot {robot}), on its Pi-puck:' in lines
    assert result['clock']['step'] == STEPS
    score = float(lines[-1].removeprefix('score '))
    assert result['scores'] and score == result['scores'][-1]
    recording = read_recording(tmp_path / 'trial' / 'trial.mcap')
    recorded = [m for m in recording.messages if m.topic == '/tracking/score']
    assert len(recorded) == STEPS + 1
    assert (tmp_path / 'trial' / 'mission.yaml').exists()
    assert_every_wheel_stopped_after(result, result['clock']['at'])
    assert not result['group_left']  # the tracker, lab tracker and recorder ended with it


def test_ctrl_c_mid_trial_stops_every_wheel_and_ends_every_process(tmp_path):
    result = trial(tmp_path, '--interrupt-at', '5')
    assert result['returncode'] == 130, result['stderr']
    assert 'interrupted; every wheel was sent a stop' in result['stderr']
    assert 5 <= result['clock']['step'] < STEPS
    assert_every_wheel_stopped_after(result, result['clock']['at'])
    assert not result['group_left']  # the tracker, lab tracker and recorder ended with it
