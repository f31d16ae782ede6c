"""`replay` on damaged recordings says what is wrong in one line and uses what is readable;
`replay --info` summarises a recording and `replay --render` draws it."""

from __future__ import annotations

from pathlib import Path
import shutil
import struct
import subprocess

import pytest

from maple_design.recording.mcap_reading import read_recording, RecordingError
from support.design_runs import shortened_mission
from support.repository import WORKSPACE
from support.ros_processes import in_loopback_namespace, ros_environment

pytestmark = [pytest.mark.slow]

ROS2 = str(WORKSPACE / 'bin' / 'ros2')
DATA_END_BYTES = 13
"""An MCAP DataEnd record: opcode, length, data-section CRC."""
CHOCOLATE = ('--fsm-config --nstates 2 --s0 0 --rwm0 4 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.57 '
             '--s1 2 --n1 1 --n1x0 0 --c1x0 2 --p1x0 0.57')


@pytest.fixture(scope='module')
def whole(tmp_path_factory) -> Path:
    """A batch recording of 20 robots for 8 s: a few compressed chunks."""
    folder = tmp_path_factory.mktemp('recordings')
    mission = shortened_mission(folder, 'aggregation', 8.0)
    result = subprocess.run([ROS2, 'run', 'maple_design', 'episode', '--mission', str(mission),
                             '--software', CHOCOLATE, '--seeds', '5', '--record', str(folder)],
                            env=ros_environment(), capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return folder / f'{mission.stem}-seed5.mcap'


def replay(*arguments: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    command = [ROS2, 'run', 'maple_design', 'replay', *arguments]
    return subprocess.run(['timeout', '-k', '5', '120', *in_loopback_namespace(command)],
                          env=ros_environment(), capture_output=True, text=True, cwd=cwd)


def cut(source: Path, target: Path, fraction: float) -> Path:
    data = source.read_bytes()
    target.write_bytes(data[:int(len(data) * fraction)])
    return target


def test_a_whole_recording_has_no_problem_and_every_message(whole):
    recording = read_recording(whole)
    assert recording.problem is None and recording.profile == 'ros2'
    assert sum(m.topic == '/tracking/poses' for m in recording.messages) == 81


def test_a_recording_cut_in_the_middle_gives_the_messages_before_the_cut(whole, tmp_path):
    messages = read_recording(whole).messages
    damaged = read_recording(cut(whole, tmp_path / 'cut.mcap', 0.5))
    assert 'truncated or corrupted' in damaged.problem
    assert 0 < len(damaged.messages) < len(messages)
    assert damaged.messages == messages[:len(damaged.messages)]
    assert damaged.channels == read_recording(whole).channels


def test_a_corrupted_recording_gives_the_messages_before_the_damage(whole, tmp_path):
    data = bytearray(whole.read_bytes())
    middle = len(data) // 2
    data[middle:middle + 64] = bytes(64)
    (tmp_path / 'corrupt.mcap').write_bytes(bytes(data))
    damaged = read_recording(tmp_path / 'corrupt.mcap')
    messages = read_recording(whole).messages
    assert 'truncated or corrupted' in damaged.problem
    assert damaged.messages == messages[:len(damaged.messages)]


def test_an_unfinished_recording_without_summary_is_read_linearly(whole, tmp_path):
    data = whole.read_bytes()
    partial = tmp_path / 'run.mcap.partial'
    summary_start = struct.unpack('<Q', data[-28:-20])[0]  # Footer, then the closing magic
    partial.write_bytes(data[:summary_start - DATA_END_BYTES])  # no DataEnd, summary, footer
    recording = read_recording(partial)
    assert 'unfinished (it ends without a summary)' in recording.problem
    assert len(recording.messages) == len(read_recording(whole).messages)


def test_a_missing_recording_points_at_its_unfinished_file(tmp_path):
    (tmp_path / 'run.mcap.partial').write_bytes(b'')
    with pytest.raises(RecordingError, match=r'no such recording \(an unfinished one is at'):
        read_recording(tmp_path / 'run.mcap')


@pytest.mark.graph
def test_replay_names_the_damage_in_one_line_and_plays_what_is_readable(whole, tmp_path):
    damaged = cut(whole, tmp_path / 'cut.mcap', 0.5)
    readable = sum(message.topic != '/tf' for message in read_recording(damaged).messages)
    result = replay(str(damaged), '--rate', '50', '--wait', '0')
    assert result.returncode == 0, result.stderr
    assert result.stderr.strip().splitlines() == [
        f'replay: {read_recording(damaged).problem}; using what is readable',
        'replay: /tf is not republished: message type tf2_msgs/msg/TFMessage is not installed']
    assert f'replayed {readable} messages' in result.stdout


def test_replay_info_summarises_topics_counts_duration_and_metadata(whole, tmp_path):
    result = replay('--info', str(whole))
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].endswith('8.000 s (from 0.000 s)') and '105 topics' in lines[0]
    assert 'metadata rosbag2: version 9, ROS jazzy, storage mcap, ' in result.stdout
    for expected in ('  mission: short-aggregation', '  seed: 5', f'  software: {CHOCOLATE}',
                     '  profile: automode'):
        assert expected in lines
    assert any(line.split() == ['/tracking/poses', 'geometry_msgs/msg/PoseArray', '81']
               for line in lines)
    damaged = replay('--info', str(cut(whole, tmp_path / 'cut.mcap', 0.5)))
    assert damaged.returncode == 0 and 'problem: ' in damaged.stdout


@pytest.mark.parametrize('suffix', ['.png', '.gif'])
def test_replay_render_draws_the_recorded_episode(whole, tmp_path, suffix):
    out = tmp_path / f'run{suffix}'
    result = replay('--render', str(out), str(cut(whole, tmp_path / 'cut.mcap', 0.7)))
    assert result.returncode == 0, result.stderr
    assert out.read_bytes()[:4] in (b'\x89PNG', b'GIF8')


@pytest.mark.skipif(shutil.which('ffmpeg') is not None, reason='ffmpeg is installed')
def test_replay_render_to_mp4_without_ffmpeg_is_one_clear_line(whole, tmp_path):
    result = replay('--render', str(tmp_path / 'run.mp4'), str(whole))
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and 'ffmpeg' in result.stderr
