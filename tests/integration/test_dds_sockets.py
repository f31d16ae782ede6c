"""Regression for issue 24 (item 3): every DDS socket of a graph's processes is bound to
loopback, so nothing on the network can reach it, even with a network interface present."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from maple_design.ros.dds_scope import is_loopback
from support.repository import ROOT
from support.ros_processes import (
    in_loopback_namespace,
    loopback_namespace_available,
    ros_environment,
)

DRIVER = ROOT / 'tests' / 'support' / 'dds_socket_driver.py'

pytestmark = [pytest.mark.graph, pytest.mark.slow]


@pytest.mark.skipif(not loopback_namespace_available(),
                    reason='needs a private network namespace (root) to add a test interface')
def test_two_processes_exchanging_messages_bind_every_udp_socket_to_loopback(tmp_path):
    out = tmp_path / 'sockets.json'
    command = [sys.executable, str(DRIVER), '--out', str(out), '--timeout', '40']
    result = subprocess.run(['timeout', '-k', '5', '90', *in_loopback_namespace(command)],
                            env=ros_environment(), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    outcome = json.loads(out.read_text())
    assert outcome['returncodes'] == {'publisher': 0, 'subscriber': 0}, result.stderr
    for name, sockets in outcome['sockets'].items():
        assert sockets, f'no UDP socket of the {name} was seen'
        outside = [f'{address}:{port}' for address, port in sockets if not is_loopback(address)]
        assert not outside, f'the {name} has DDS sockets beyond loopback: {outside}'
