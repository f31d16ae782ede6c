"""Foxglove's parsers and rosbags decode every message of a batch and a graph recording.

Issue 22: every message of every topic, /tf included, of a batch `episode --record` and of a
graph episode (the recorder node), and every point cloud's frame has a transform to the arena
at its stamp. The channels' QoS and type hashes are what rosbag2 records of live publishers.
"""

from __future__ import annotations

from collections import Counter
import json
from pathlib import Path
import subprocess
import sys

import pytest

from maple_controller.contract import topics
from maple_controller.contract.schemas import qos_to_yaml, TYPE_HASHES
from maple_design.recording.mcap_reading import read_recording
from support.design_runs import shortened_mission
from support.recording_readers import (
    clouds_without_a_transform_to_the_arena,
    foxglove_decoded,
    rosbags_decoded,
)
from support.repository import WORKSPACE
from support.ros_processes import in_loopback_namespace, ros_environment

ROS2 = str(WORKSPACE / 'bin' / 'ros2')
OFFERS_DRIVER = Path(__file__).parents[1] / 'support' / 'rosbag2_offers_driver.py'
CHOCOLATE = ('--fsm-config --nstates 2 --s0 0 --rwm0 4 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.57 '
             '--s1 2 --n1 1 --n1x0 0 --c1x0 2 --p1x0 0.57')
DURATION_S = 2.0
ROBOTS = 20


def recorded_episode(tmp_path: Path, *extra: str) -> Path:
    mission = shortened_mission(tmp_path, 'foraging', DURATION_S)
    command = [ROS2, 'run', 'maple_design', 'episode', '--mission', str(mission), '--software',
               CHOCOLATE, '--seeds', '2', '--record', str(tmp_path / 'records'), *extra]
    if '--graph' in extra:
        command = ['timeout', '-k', '5', '240', *in_loopback_namespace(command)]
    result = subprocess.run(command, env=ros_environment(), capture_output=True, text=True,
                            timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    return tmp_path / 'records' / f'{mission.stem}-seed2.mcap'


def check_readers(path: Path) -> None:
    ours = dict(Counter(message.topic for message in read_recording(path).messages))
    assert set(ours) == {name for name, _ in topics.recorded_topics(ROBOTS)}
    steps = round(DURATION_S * 10) + 1
    assert ours['/tf'] == ours['/tracking/poses'] == steps
    for reader in (foxglove_decoded, rosbags_decoded):
        decoded = reader(path)
        assert decoded['counts'] == ours, reader.__name__
        assert len(decoded['clouds']) == ROBOTS * 4 * ours['/clock'], reader.__name__
        assert clouds_without_a_transform_to_the_arena(decoded) == [], reader.__name__
        assert decoded['frames'] == {'/arena/markers': ['arena'], '/tracking/poses': ['arena']}


def test_every_message_of_a_batch_recording_decodes_in_foxglove_and_rosbags(tmp_path):
    check_readers(recorded_episode(tmp_path))


@pytest.mark.graph
@pytest.mark.slow
def test_every_message_of_a_graph_recording_decodes_in_foxglove_and_rosbags(tmp_path):
    check_readers(recorded_episode(tmp_path, '--graph'))


@pytest.mark.graph
def test_recorded_qos_and_type_hashes_are_what_rosbag2_records_of_live_publishers():
    command = [sys.executable, str(OFFERS_DRIVER)]
    result = subprocess.run(['timeout', '-k', '5', '60', *in_loopback_namespace(command)],
                            env=ros_environment(), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    offers = json.loads(result.stdout)
    live = topics.all_topics(1)
    assert sorted(offers) == sorted(name for name, _ in live)
    for name, topic in live:
        assert offers[name] == [qos_to_yaml(topic.qos), TYPE_HASHES[topic.type_name]], name
