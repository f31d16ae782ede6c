"""`ros2 run maple_design replay` republishes a recording's messages, byte for byte, in order."""

from __future__ import annotations

import json
from pathlib import Path
import subprocess
import sys

import pytest

from maple_design.recording.mcap_reading import read_recording, RecordingError, replay_offsets_s
from support.recordings import record_steps, synthetic_steps
from support.repository import WORKSPACE
from support.ros_processes import in_loopback_namespace, ros_environment

DRIVER = Path(__file__).parents[1] / 'support' / 'replay_driver.py'
ROBOTS, STEPS = 3, 10


def record(path: Path) -> Path:
    return record_steps(path, ROBOTS, synthetic_steps(9, ROBOTS, STEPS))


def same_cdr(sent: bytes, received: bytes) -> bool:
    """The same CDR message, allowing the up to 3 zero bytes DDS pads a message to 4 with."""
    padding = received[len(sent):]
    return received[:len(sent)] == sent and len(padding) < 4 and not any(padding)


@pytest.mark.graph
@pytest.mark.slow
def test_every_recorded_message_is_republished_in_order(tmp_path):
    recording = record(tmp_path / 'run.mcap')
    out = tmp_path / 'received.json'
    command = [sys.executable, str(DRIVER), str(recording), '--out', str(out)]
    result = subprocess.run(['timeout', '-k', '5', '120', *in_loopback_namespace(command)],
                            env=ros_environment(), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    replayed = json.loads(out.read_text())
    assert replayed['returncode'] == 0, replayed['output']
    expected: dict[str, list[str]] = {}
    for message in read_recording(recording).messages:
        if message.topic != '/tf':  # tf2_msgs: no PyPI wheel, so not live
            expected.setdefault(message.topic, []).append(message.data.hex())
    assert replayed['received'].keys() == expected.keys()
    for topic, messages in expected.items():
        received = replayed['received'][topic]
        assert len(received) == len(messages), topic
        for sent, got in zip(messages, received, strict=True):
            assert same_cdr(bytes.fromhex(sent), bytes.fromhex(got)), topic
    assert f'replayed {sum(map(len, expected.values()))} messages' in replayed['output']


def test_the_recorded_qos_is_read_back(tmp_path):
    channels = {c.topic: c for c in read_recording(record(tmp_path / 'run.mcap')).channels}
    assert channels['/tracking/score'].transient_local and channels['/tracking/score'].reliable
    assert not channels['/epuck_00/proximity'].transient_local
    assert channels['/epuck_00/proximity'].type_name == 'sensor_msgs/msg/PointCloud2'


def test_replay_timing_follows_log_times_scaled_by_the_rate():
    assert replay_offsets_s([10**9, 10**9, 2 * 10**9], rate=2.0) == [0.0, 0.0, 0.5]
    with pytest.raises(ValueError, match='rate must be positive'):
        replay_offsets_s([0], rate=0.0)


def test_a_file_that_is_not_a_recording_is_one_line_and_a_failure(tmp_path):
    bogus = tmp_path / 'notes.mcap'
    bogus.write_text('hello')
    with pytest.raises(RecordingError, match='not a readable MCAP file'):
        read_recording(bogus)
    result = subprocess.run([str(WORKSPACE / 'bin' / 'ros2'), 'run', 'maple_design', 'replay',
                             str(bogus)], env=ros_environment(), capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        f'replay: {bogus}: not a readable MCAP file (' + result.stderr.split('(', 1)[1].strip()]


def test_an_unfinished_recording_is_named_as_such(tmp_path):
    with pytest.raises(RecordingError, match='no such recording'):
        read_recording(tmp_path / 'missing.mcap')
