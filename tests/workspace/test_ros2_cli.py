"""The `ros2` stand-in resolves through the ament index as ros2cli does: run, pkg, topic echo."""

from __future__ import annotations

import json
import os
from pathlib import Path
import signal
import stat
import subprocess
import sys
import time

import pytest

from support.repository import PACKAGES, WORKSPACE

ROS2 = str(WORKSPACE / 'bin' / 'ros2')


def ros2(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([ROS2, *args], capture_output=True, text=True, env=env, timeout=60)


def executable(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    path.chmod(path.stat().st_mode | stat.S_IXUSR)
    return path


@pytest.fixture
def echo_package(tmp_path) -> dict[str, str]:
    """An ament prefix holding `fake_pkg`: `echo` reports its argv and environment and exits with
    its first argument (7 by default); `sleeper` waits a minute and exits 3 on SIGTERM."""
    prefix = tmp_path / 'prefix'
    marker = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / 'fake_pkg'
    marker.parent.mkdir(parents=True)
    marker.touch()
    executable(prefix / 'lib' / 'fake_pkg' / 'echo',
               f'#!{sys.executable}\nimport json, os, sys\n'
               'print(json.dumps({"argv": sys.argv[1:], "mark": os.environ.get("MARK"), '
               '"range": os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE"), '
               '"profile": os.environ.get("FASTRTPS_DEFAULT_PROFILES_FILE")}))\n'
               'sys.exit(int(sys.argv[1]) if sys.argv[1:2] and sys.argv[1].isdigit() else 7)\n')
    executable(prefix / 'lib' / 'fake_pkg' / 'sleeper',
               f'#!{sys.executable}\nimport signal, sys, time\n'
               'signal.signal(signal.SIGTERM, lambda *_: sys.exit(3))\n'
               'print("sleeping", flush=True)\ntime.sleep(60)\n')
    (prefix / 'lib' / 'fake_pkg' / 'not_executable').write_text('')
    env = dict(os.environ)
    env['AMENT_PREFIX_PATH'] = f'{prefix}:{env["AMENT_PREFIX_PATH"]}'
    return env


def test_an_unknown_package_is_one_line_and_a_failure():
    result = ros2('run', 'no_such_pkg', 'x')
    assert result.returncode != 0
    assert result.stderr.strip().splitlines() == ["Package 'no_such_pkg' not found"]


def test_an_unknown_executable_is_one_line_naming_it_and_its_package():
    result = ros2('run', 'maple_design', 'no_such_exe')
    assert result.returncode != 0
    assert result.stderr.strip().splitlines() == [
        "No executable 'no_such_exe' found in package 'maple_design'"]


def test_pkg_executables_lists_what_exists():
    result = ros2('pkg', 'executables', 'maple_design')
    assert result.returncode == 0
    assert 'maple_design check' in result.stdout.splitlines()


def test_pkg_executables_full_path_points_into_lib_of_the_package():
    result = ros2('pkg', 'executables', '--full-path', 'maple_design')
    path = Path(result.stdout.splitlines()[0])
    assert path.parent.name == 'maple_design' and path.parent.parent.name == 'lib'


def test_pkg_list_holds_the_suite_and_the_message_packages():
    listed = ros2('pkg', 'list').stdout.splitlines()
    assert set(PACKAGES) | {'std_msgs', 'sensor_msgs', 'geometry_msgs'} <= set(listed)
    assert listed == sorted(listed)


def test_arguments_pass_through_untouched_and_the_exit_code_returns(echo_package):
    args = ['--ros-args', '-p', 'mission:=foraging', '-r', '__ns:=/x', '--', 'a b', '--help']
    result = ros2('run', 'fake_pkg', 'echo', *args, env=echo_package)
    assert result.returncode == 7
    assert json.loads(result.stdout.splitlines()[0])['argv'] == args


def test_the_child_runs_with_dds_kept_on_this_host(echo_package):
    echo_package['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'SUBNET'
    echo_package['FASTRTPS_DEFAULT_PROFILES_FILE'] = '/elsewhere.xml'
    seen = json.loads(ros2('run', 'fake_pkg', 'echo', env=echo_package).stdout.splitlines()[0])
    assert seen['range'] == 'SYSTEM_DEFAULT'
    assert seen['profile'] == str(WORKSPACE / 'fastdds-loopback.xml')


def test_a_file_without_the_executable_bit_is_not_an_executable(echo_package):
    listed = ros2('pkg', 'executables', 'fake_pkg', env=echo_package).stdout.split()
    assert listed == ['fake_pkg', 'echo', 'fake_pkg', 'sleeper']
    assert ros2('run', 'fake_pkg', 'not_executable', env=echo_package).returncode != 0


@pytest.mark.parametrize('prefix', [['--prefix', 'env MARK=1'], ['--prefix=env MARK=1']],
                         ids=['separate value', 'equals form'])
def test_the_prefix_option_wraps_the_executable(echo_package, prefix):
    result = ros2('run', *prefix, 'fake_pkg', 'echo', 'x', env=echo_package)
    seen = json.loads(result.stdout.splitlines()[0])
    assert result.returncode == 7 and seen['argv'] == ['x'] and seen['mark'] == '1'


@pytest.mark.parametrize('code', [1, 7, 255])
def test_a_failed_executable_is_reported_as_ros2cli_does_and_its_code_returns(echo_package,
                                                                               code):
    result = ros2('run', 'fake_pkg', 'echo', str(code), env=echo_package)
    assert result.returncode == code
    assert result.stdout.splitlines()[-1] == f'[ros2run]: Process exited with failure {code}'


def test_a_successful_executable_prints_nothing_more(echo_package):
    result = ros2('run', 'fake_pkg', 'echo', '0', env=echo_package)
    assert result.returncode == 0 and len(result.stdout.splitlines()) == 1


def test_a_signal_to_the_stand_in_reaches_the_executable(echo_package):
    process = subprocess.Popen([ROS2, 'run', 'fake_pkg', 'sleeper'], env=echo_package,
                               stdout=subprocess.PIPE, text=True)
    assert process.stdout.readline() == 'sleeping\n'
    process.send_signal(signal.SIGTERM)
    output, _ = process.communicate(timeout=30)
    assert process.returncode == 3
    assert output.splitlines() == ['[ros2run]: Process exited with failure 3']


def test_an_executable_killed_by_a_signal_is_named_and_kills_the_stand_in_alike(echo_package):
    process = subprocess.Popen([ROS2, 'run', 'fake_pkg', 'sleeper'], env=echo_package,
                               stdout=subprocess.PIPE, text=True)
    assert process.stdout.readline() == 'sleeping\n'
    child = next(int(pid) for pid in
                 Path(f'/proc/{process.pid}/task/{process.pid}/children').read_text().split())
    os.kill(child, signal.SIGKILL)
    output, _ = process.communicate(timeout=30)
    assert output.splitlines() == ['[ros2run]: Killed']
    assert process.returncode == -signal.SIGKILL


def test_a_real_ros2cli_on_path_is_used_instead(tmp_path):
    executable(tmp_path / 'ros2', '#!/bin/sh\necho "real ros2cli $*"\n')
    env = dict(os.environ)
    env['PATH'] = f'{WORKSPACE / "bin"}:{tmp_path}:{env["PATH"]}'
    result = subprocess.run(['ros2', 'pkg', 'list'], capture_output=True, text=True, env=env)
    assert result.stdout.strip() == 'real ros2cli pkg list'


def test_a_stand_in_killed_outright_takes_the_executable_with_it(echo_package):
    process = subprocess.Popen([ROS2, 'run', 'fake_pkg', 'sleeper'], env=echo_package,
                               stdout=subprocess.PIPE, text=True)
    assert process.stdout.readline() == 'sleeping\n'
    child = int(Path(f'/proc/{process.pid}/task/{process.pid}/children').read_text().split()[0])
    process.kill()
    process.wait(timeout=30)
    deadline = time.monotonic() + 10
    while Path(f'/proc/{child}').exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not Path(f'/proc/{child}').exists() or 'Z' in (
        Path(f'/proc/{child}/stat').read_text().split()[2])


def test_topic_echo_is_the_suite_s_echo():
    result = ros2('topic', 'echo', '/tf', '--once')
    assert result.returncode == 2
    assert result.stderr.startswith('echo: /tf is recorded, not live')


def test_a_topic_verb_other_than_echo_is_one_line_and_a_failure():
    result = ros2('topic', 'list')
    assert result.returncode == 1
    assert result.stderr.splitlines()[0] == "only 'ros2 topic echo' is in this stand-in"
