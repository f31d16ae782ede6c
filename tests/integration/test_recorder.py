"""The recorder node writes what it hears as rosbag2 would: a replayed run records back alike."""

from __future__ import annotations

from pathlib import Path
import subprocess
import sys

import pytest

from maple_design.recording.mcap_reading import read_recording
from support.recordings import record_steps, synthetic_steps
from support.ros_processes import in_loopback_namespace, ros_environment

DRIVER = Path(__file__).parents[1] / 'support' / 'record_replay_driver.py'
ROBOTS, STEPS = 3, 8

pytestmark = [pytest.mark.graph, pytest.mark.slow]


def by_topic(path: Path) -> dict[str, list[bytes]]:
    messages: dict[str, list[bytes]] = {}
    for message in read_recording(path).messages:
        messages.setdefault(message.topic, []).append(message.data)
    return messages


def test_a_replayed_recording_records_back_to_the_same_messages(tmp_path):
    original = tmp_path / 'batch.mcap'
    steps = synthetic_steps(4, ROBOTS, STEPS)
    record_steps(original, ROBOTS, steps)
    copy = tmp_path / 'graph.mcap'
    command = [sys.executable, str(DRIVER), str(original), str(copy), '--robots', str(ROBOTS)]
    result = subprocess.run(['timeout', '-k', '5', '120', *in_loopback_namespace(command)],
                            env=ros_environment(), capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    assert not copy.with_name('graph.mcap.partial').exists()
    assert [c.topic for c in read_recording(copy).channels] == \
        [c.topic for c in read_recording(original).channels]
    recorded, expected = by_topic(copy), by_topic(original)
    assert recorded.keys() == expected.keys()
    for topic, messages in expected.items():
        got = recorded[topic]
        assert len(got) == len(messages), topic
        for sent, back in zip(messages, got, strict=True):
            assert back[:len(sent)] == sent and not any(back[len(sent):]), topic
