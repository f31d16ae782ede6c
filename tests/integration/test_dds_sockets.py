"""Regression for issue 24 (item 3): every DDS socket of a graph's processes is bound to
loopback, so nothing on the network can reach it, even with a network interface present."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from maple_design.ros.dds_scope import is_loopback
from support.design_runs import shortened_mission
from support.repository import ROOT, WORKSPACE
from support.ros_processes import (
    in_loopback_namespace,
    loopback_namespace_available,
    ros_environment,
)

CHOCOLATE = ('--fsm-config --nstates 2 --s0 0 --rwm0 4 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.57 '
             '--s1 2 --n1 1 --n1x0 0 --c1x0 2 --p1x0 0.57')

pytestmark = [pytest.mark.graph, pytest.mark.slow]


needs_namespace = pytest.mark.skipif(
    not loopback_namespace_available(),
    reason='needs a private network namespace (root) to add a test interface')


def sockets_seen(tmp_path, *options: str) -> tuple[dict, str]:
    """Run the driver in a loopback namespace: (its outcome, its standard error)."""
    out = tmp_path / 'sockets.json'
    command = [sys.executable, '-m', 'support.dds_socket_driver', '--out', str(out),
               '--timeout', '60', *options]
    environment = ros_environment()
    environment['PATH'] = f'{WORKSPACE / "bin"}:{environment["PATH"]}'
    result = subprocess.run(['timeout', '-k', '5', '120', *in_loopback_namespace(command)],
                            env=environment, capture_output=True, text=True, cwd=ROOT / 'tests')
    assert result.returncode == 0, result.stderr
    return json.loads(out.read_text()), result.stderr


def beyond_loopback(sockets: dict[str, list]) -> dict[str, list[str]]:
    """The sockets of each process bound to a non-loopback address."""
    outside = {name: [f'{address}:{port}' for address, port in found
                      if not is_loopback(address)] for name, found in sockets.items()}
    return {name: found for name, found in outside.items() if found}


@needs_namespace
def test_two_processes_exchanging_messages_bind_every_udp_socket_to_loopback(tmp_path):
    outcome, stderr = sockets_seen(tmp_path)
    assert outcome['interface_added'], 'the test interface could not be added'
    assert outcome['returncodes'] == {'publisher': 0, 'subscriber': 0}, stderr
    assert set(outcome['sockets']) == {'publisher: contract_peer.py',
                                       'subscriber: contract_peer.py'}, outcome['processes']
    assert beyond_loopback(outcome['sockets']) == {}


@needs_namespace
def test_every_process_of_a_graph_episode_binds_every_udp_socket_to_loopback(tmp_path):
    mission = shortened_mission(tmp_path, 'aggregation', 4.0)
    outcome, stderr = sockets_seen(tmp_path, '--episode', str(mission), '--software', CHOCOLATE)
    assert outcome['returncodes'] == {'episode': 0}, stderr
    executables = {name.split(': ')[1] for name in outcome['sockets']}
    assert {'maple_sim/simulator', 'maple_tracking/tracker', 'maple_controller/controller',
            'maple_design/episode'} <= executables, outcome['processes']
    assert beyond_loopback(outcome['sockets']) == {}
