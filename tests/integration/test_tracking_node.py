"""The tracking node scores a foraging episode from /tracking/poses like the pure referee."""

from __future__ import annotations

import json
from pathlib import Path
import subprocess
import sys

import pytest

from support.repository import WORKSPACE
from support.ros_processes import in_loopback_namespace, ros_environment

DRIVER = Path(__file__).parents[1] / 'support' / 'tracker_driver.py'

pytestmark = [pytest.mark.graph, pytest.mark.slow]


def drive(tmp_path, skip: int = -1, stall: int = 0) -> dict:
    out = tmp_path / 'result.json'
    command = [sys.executable, str(DRIVER), '--out', str(out), '--skip', str(skip),
               '--stall', str(stall)]
    result = subprocess.run(['timeout', '-k', '5', '120', *in_loopback_namespace(command)],
                            env=ros_environment(), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return json.loads(out.read_text())


def test_the_tracker_publishes_every_steps_score_and_reports_a_missing_step(tmp_path):
    result = drive(tmp_path, skip=7)
    # The score before any step, then one per step 1..1200 but the missing one.
    assert len(result['scores']) == 1 + 1200 - 1
    assert result['scores'][0] == 0.0
    # Loaded at steps 1..199, delivers at 200, again at 600 and 1000: three items.
    assert result['scores'][-1] == 3.0
    assert 'poses of steps [7] never arrived' in result['output']
    assert 'final score 3.0 (1 steps missing)' in result['output']
    assert result['returncode'] == 0


def test_a_tracker_stalled_for_many_steps_still_scores_every_one_of_them(tmp_path):
    # Stopped while the first 40 steps' poses arrive (4 times a stream topic's depth): a
    # tracker starved of CPU behind a lockstep simulator, which does not wait for it.
    result = drive(tmp_path, stall=40)
    assert len(result['scores']) == 1 + 1200
    assert result['scores'][-1] == 3.0
    assert 'never arrived' not in result['output']
    assert 'final score 3.0 (0 steps missing)' in result['output']


def test_a_bad_mission_is_one_line_and_a_failure(tmp_path):
    env = ros_environment()
    result = subprocess.run(
        [str(WORKSPACE / 'bin' / 'ros2'), 'run', 'maple_tracking', 'tracker', '--ros-args', '-p',
         f'mission:={tmp_path / "nowhere.yaml"}'], env=env, capture_output=True, text=True,
        timeout=60)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and 'nowhere.yaml' in lines[0]
