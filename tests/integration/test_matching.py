"""A controller or tracker given `listeners` starts listening only once it will be heard.

DDS matches endpoints from each end on its own; this is what keeps a recorder from missing a
controller's first commands or the tracker's first scores in a graph episode.
"""

from __future__ import annotations

import json
from pathlib import Path
import subprocess
import sys

import pytest

from support.ros_processes import in_loopback_namespace, ros_environment

DRIVER = Path(__file__).parents[1] / 'support' / 'matching_driver.py'

pytestmark = [pytest.mark.graph, pytest.mark.slow]


def test_controller_and_tracker_subscribe_once_their_publishers_have_listeners():
    command = [sys.executable, str(DRIVER)]
    result = subprocess.run(['timeout', '-k', '5', '60', *in_loopback_namespace(command)],
                            env=ros_environment(), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[-2000:]
    assert json.loads(result.stdout.splitlines()[-1]) == {
        'controller_before': False, 'tracker_before': False,
        'controller_after': True, 'tracker_after': True}
