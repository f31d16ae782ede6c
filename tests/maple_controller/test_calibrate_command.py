"""`ros2 run maple_controller calibrate` against a stand-in driver and operator: the file it
writes holds the bounds of what the driver published in each phase, through its tables."""

from __future__ import annotations

import json
from pathlib import Path
import subprocess
import sys

import pytest

from maple_controller.calibration import load_calibration
from support.ros_processes import in_loopback_namespace, ros_environment

DRIVER = Path(__file__).parents[1] / 'support' / 'calibrate_driver.py'

pytestmark = [pytest.mark.graph, pytest.mark.slow]


def test_calibrate_records_each_phase_from_the_driver_and_writes_the_robots_file(tmp_path):
    folder, out = tmp_path / 'calibration', tmp_path / 'result.json'
    command = [sys.executable, str(DRIVER), '--folder', str(folder), '--out', str(out)]
    run = subprocess.run(['timeout', '-k', '5', '90', *in_loopback_namespace(command)],
                         env=ros_environment(), capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    result = json.loads(out.read_text())
    assert result['returncode'] == 0, result['output']
    assert len(result['instructions']) == 6
    written = load_calibration(folder / 'epuck_03.yaml')
    assert written.robot == 'epuck_03'
    assert written.proximity_min == tuple(120.0 + k for k in range(8))
    assert written.proximity_max == tuple(2400.0 + 20 * k for k in range(8))
    assert written.light_base == (4096 - 3950.0,) * 8
    assert written.ground_black == (310.0, 305.0, 300.0)
    assert written.ground_white == (960.0, 980.0, 1000.0)
    assert f'wrote {folder / "epuck_03.yaml"}' in result['output']


def test_a_silent_driver_is_one_line(tmp_path):
    command = [str(Path(__file__).parents[2] / 'ros2_ws' / 'bin' / 'ros2'), 'run',
               'maple_controller', 'calibrate', '--robot', 'epuck_77', '--calibration',
               str(tmp_path), '--still', '0.1']
    run = subprocess.run(['timeout', '-k', '5', '60', *in_loopback_namespace(command)],
                         env=ros_environment(), capture_output=True, text=True,
                         stdin=subprocess.DEVNULL)
    assert run.returncode == 1
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1
    assert "no readings from epuck_77's driver on /driver/epuck_77/ps0" in lines[0]
    assert not (tmp_path / 'epuck_77.yaml').exists()
