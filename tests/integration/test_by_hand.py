"""The README's by-hand workflow (docs/by-hand.md) works as written: its commands, run as they
are in one loopback-only network namespace, make scores flow and record a readable run."""

from __future__ import annotations

import json
from pathlib import Path
import re
import subprocess
import sys

import pytest

from maple_design.recording.mcap_reading import read_recording
from support.repository import WORKSPACE
from support.ros_processes import in_loopback_namespace, ros_environment

DOC = Path(__file__).parents[2] / 'docs' / 'by-hand.md'
DRIVER = Path(__file__).parents[1] / 'support' / 'by_hand_driver.py'
SCORES = 30

pytestmark = [pytest.mark.graph, pytest.mark.slow]


def documented_commands() -> list[str]:
    """Every `ros2 run` line of the document's sh blocks, in order."""
    blocks = re.findall(r'```sh\n(.*?)```', DOC.read_text(), flags=re.DOTALL)
    return [line.strip() for block in blocks for line in block.splitlines()
            if line.strip().startswith('ros2 run ')]


def test_the_document_shows_a_realtime_simulator_controllers_and_a_tracker():
    commands = documented_commands()
    assert any('maple_sim simulator' in c and 'realtime:=true' in c for c in commands)
    assert sum('maple_controller controller' in c for c in commands) >= 2
    assert any('maple_tracking tracker' in c for c in commands)


@pytest.fixture(scope='module')
def by_hand_run(tmp_path_factory) -> tuple[Path, dict]:
    """The document's commands, run once: (their folder, the driver's outcome)."""
    tmp_path = tmp_path_factory.mktemp('by-hand')
    commands = documented_commands()
    live = [c for c in commands if 'maple_design replay' not in c]
    after = [c for c in commands if 'maple_design replay' in c]
    (tmp_path / 'commands.json').write_text(json.dumps({'live': live, 'after': after}))
    environment = ros_environment()
    environment['PATH'] = f'{WORKSPACE / "bin"}:{environment["PATH"]}'
    driver = [sys.executable, str(DRIVER), 'commands.json', '--out', 'result.json',
              '--scores', str(SCORES)]
    result = subprocess.run(['timeout', '-k', '5', '240', *in_loopback_namespace(driver)],
                            cwd=tmp_path, env=environment, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    return tmp_path, json.loads((tmp_path / 'result.json').read_text())


def test_the_documented_commands_run_a_scored_episode_and_record_it(by_hand_run):
    tmp_path, outcome = by_hand_run
    logs = '\n'.join(process['output'] for process in outcome['live'])
    assert len(outcome['scores']) >= SCORES, logs[-3000:]
    assert all(0.0 <= score <= 1.0 for score in outcome['scores'])
    assert all(process['returncode'] in (0, -2) for process in outcome['live']), logs[-3000:]
    recording = read_recording(tmp_path / 'by-hand.mcap')
    assert recording.problem is None
    assert sum(m.topic == '/tracking/score' for m in recording.messages) >= SCORES // 2
    info, drawing, replay = outcome['after']
    assert info['returncode'] == 0 and '/tracking/poses' in info['output'], info['output']
    assert drawing['returncode'] == 0 and (tmp_path / 'by-hand.gif').stat().st_size > 0, (
        drawing['output'])
    assert replay['returncode'] == 0 and 'replayed' in replay['output'], replay['output']


def test_every_node_of_the_documented_graph_has_a_name_of_its_own(by_hand_run):
    # regression for issue 22 (item 5): both controller processes had a /controller_host
    _, outcome = by_hand_run
    nodes = outcome['nodes']
    assert len(nodes) == len(set(nodes)), sorted(n for n in nodes if nodes.count(n) > 1)
    controllers = {f'/epuck_{robot:02d}/controller' for robot in range(20)}
    assert controllers <= set(nodes)
    assert {'/simulator', '/tracker', '/recorder', '/by_hand_listener'} <= set(nodes)
