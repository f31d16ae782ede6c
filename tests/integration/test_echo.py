"""`ros2 run maple_design echo TOPIC` prints a live topic as `ros2 topic echo` does."""

from __future__ import annotations

import json
from pathlib import Path
import subprocess
import sys

import pytest

from support.ros_processes import in_loopback_namespace, ros_environment

DRIVER = Path(__file__).parents[1] / 'support' / 'echo_driver.py'

pytestmark = [pytest.mark.graph]


def echoed(*arguments: str) -> dict:
    command = [sys.executable, str(DRIVER), *arguments]
    result = subprocess.run(['timeout', '-k', '5', '60', *in_loopback_namespace(command)],
                            env=ros_environment(), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def test_the_latched_score_is_printed_once_as_yaml_then_a_separator():
    result = echoed('/tracking/score', '--once')
    assert result['returncode'] == 0, result['stderr']
    assert result['stdout'] == 'data: 0.25\n---\n'


def test_a_topic_that_is_only_recorded_is_named_in_one_line():
    result = echoed('/tf', '--once')
    assert result['returncode'] == 2
    assert result['stderr'].strip().splitlines() == [
        'echo: /tf is recorded, not live (tf2_msgs/msg/TFMessage has no PyPI wheel): '
        'open a recording in Foxglove (docs/foxglove.md)']
