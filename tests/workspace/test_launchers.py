"""Every launcher of the project runs its processes with DDS kept on this host (the loopback
Fast DDS profile, applied as it is with the range SYSTEM_DEFAULT), and with numpy off its
AVX-512 kernels (the same results on any x86-64 CPU with AVX2)."""

from __future__ import annotations

import os
import subprocess

from support.repository import ROOT, WORKSPACE


def environment_seen_through(command: list[str]) -> dict[str, str]:
    env = dict(os.environ)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'SUBNET'
    result = subprocess.run(command, capture_output=True, text=True, env=env, cwd=ROOT,
                            timeout=120, check=True)
    return dict(line.split('=', 1) for line in result.stdout.splitlines() if '=' in line)


PROFILE = str(WORKSPACE / 'fastdds-loopback.xml')


def assert_dds_kept_on_this_host(seen: dict[str, str]) -> None:
    assert seen['FASTRTPS_DEFAULT_PROFILES_FILE'] == PROFILE
    assert seen['FASTDDS_DEFAULT_PROFILES_FILE'] == PROFILE
    assert seen['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SYSTEM_DEFAULT'


def test_enter_exports_the_loopback_profile():
    assert_dds_kept_on_this_host(environment_seen_through([str(WORKSPACE / 'enter'), 'env']))


def test_the_loopback_profile_allows_only_127_0_0_1_and_no_builtin_transports():
    text = (WORKSPACE / 'fastdds-loopback.xml').read_text()
    assert '<useBuiltinTransports>false</useBuiltinTransports>' in text
    assert '<interfaceWhiteList>\n          <address>127.0.0.1</address>\n' in text


def test_enter_keeps_numpy_off_its_avx512_kernels_without_a_warning():
    seen = environment_seen_through([str(WORKSPACE / 'enter'), 'env'])
    disabled = set(seen['NPY_DISABLE_CPU_FEATURES'].split())
    assert {'X86_V4', 'AVX512_ICL', 'AVX512_SPR'} <= disabled
    subprocess.run([str(WORKSPACE / 'enter'), 'python', '-W', 'error', '-c', 'import numpy'],
                   cwd=ROOT, timeout=120, check=True)


def test_the_environment_script_exports_the_loopback_profile():
    seen = environment_seen_through(['bash', '-c', f'source {WORKSPACE / "env.sh"} && env'])
    assert_dds_kept_on_this_host(seen)
    assert seen['RMW_IMPLEMENTATION'] == 'rmw_fastrtps_cpp'
    prefixes = seen['AMENT_PREFIX_PATH'].split(':')
    assert str(WORKSPACE / 'install') in prefixes and str(WORKSPACE / '.venv') in prefixes


def test_bootstrap_exports_the_loopback_profile_to_what_it_starts():
    script = (WORKSPACE / 'bootstrap').read_text()
    assert 'export FASTRTPS_DEFAULT_PROFILES_FILE="$ws/fastdds-loopback.xml"' in script
    assert 'export ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT' in script


def test_ci_runs_the_readme_test_command_inside_the_environment():
    readme = (ROOT / 'README.md').read_text()
    ci = (ROOT / '.ci' / 'run').read_text()
    command = 'ros2_ws/enter python -m pytest'
    assert command in readme and command in ci
