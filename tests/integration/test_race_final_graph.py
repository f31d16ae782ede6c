"""`race --final-graph` plays the designed best as a real ROS 2 graph and records it."""

from __future__ import annotations

import json
import subprocess

import pytest

from maple_design.recording.episode_recording import read_tracking
from support.design_runs import shortened_mission
from support.repository import WORKSPACE
from support.ros_processes import in_loopback_namespace, ros_environment

pytestmark = [pytest.mark.graph, pytest.mark.slow]


def test_the_final_graph_episode_scores_as_the_batch_post_evaluation(tmp_path):
    mission = shortened_mission(tmp_path, 'aggregation', 3)
    out = tmp_path / 'run'
    command = [str(WORKSPACE / 'bin' / 'ros2'), 'run', 'maple_design', 'race', '--method',
               'dummy', '--mission', str(mission), '--budget', '200', '--post-eval', '2',
               '--record', '0', '--out', str(out), '--final-graph']
    result = subprocess.run(['timeout', '-k', '5', '300', *in_loopback_namespace(command)],
                            env=ros_environment(), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[-2000:]
    post = json.loads((out / 'post-evaluation' / 'scores.json').read_text())
    recording = out / 'post-evaluation' / f'graph-seed{2**31}.mcap'
    tracking = read_tracking(recording)
    assert tracking.steps.tolist() == list(range(31))
    assert tracking.scores[-1] == post['scores'][0]
    assert f'graph episode of the best on seed {2**31}' in result.stdout
