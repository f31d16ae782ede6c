"""Batch recordings are MCAP files as rosbag2 writes them, holding exactly the values recorded."""

from __future__ import annotations

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import numpy as np
import pytest

from maple_controller.contract import topics
from maple_design.recording.episode_recording import (
    contract_channels,
    read_messages,
    read_tracking,
    transforms_from_poses,
)
from maple_design.recording.mcap_file import RecordingWriter
from maple_design.recording.mcap_reading import read_recording
from maple_design.ros.contract_loopback import synthetic_contract_step
from support.recordings import record_steps, synthetic_steps

ROBOTS, STEPS = 4, 6


@pytest.fixture
def recording(tmp_path):
    path = tmp_path / 'episode.mcap'
    steps = synthetic_steps(3, ROBOTS, STEPS)
    return record_steps(path, ROBOTS, steps, {'mission': 'test'}), steps


def test_the_recorded_poses_and_scores_are_the_values_recorded(recording):
    path, steps = recording
    tracking = read_tracking(path)
    assert tracking.steps.tolist() == list(range(STEPS))
    expected = np.stack([values.poses.position_m[0] for values in steps])
    assert tracking.position_m.tobytes() == expected.tobytes()
    assert tracking.scores.tolist() == [values.score for values in steps]


def test_mcap_ros2_support_decodes_every_message(recording):
    path, steps = recording
    with open(path, 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == 'ros2'
        decoded = list(reader.iter_decoded_messages(topics=['/tracking/poses']))
        summary = reader.get_summary()
    assert [round(m.decoded_message.poses[1].position.x, 12) for m in decoded] == \
        [round(float(v.poses.position_m[0, 1, 0]), 12) for v in steps]
    assert summary.statistics.message_count == 1 + STEPS * (ROBOTS * 5 + 4)
    assert summary.chunk_indexes, 'the file is chunked and indexed'


def test_schemas_and_channels_are_as_rosbag2_writes_them(recording):
    path, _ = recording
    with open(path, 'rb') as stream:
        summary = make_reader(stream).get_summary()
    schemas = {schema.name: schema for schema in summary.schemas.values()}
    assert set(schemas) == {'sensor_msgs/msg/PointCloud2', 'geometry_msgs/msg/TwistStamped',
                            'rosgraph_msgs/msg/Clock', 'geometry_msgs/msg/PoseArray',
                            'std_msgs/msg/Float64', 'visualization_msgs/msg/MarkerArray',
                            'tf2_msgs/msg/TFMessage'}
    assert all(schema.encoding == 'ros2msg' for schema in schemas.values())
    channels = {channel.topic: channel for channel in summary.channels.values()}
    assert set(channels) == {*topics.all_topic_names(ROBOTS), '/tf'}
    assert all(channel.message_encoding == 'cdr' for channel in channels.values())
    score = channels['/tracking/score'].metadata['offered_qos_profiles']
    assert 'durability: transient_local' in score and 'reliability: reliable' in score


def test_every_message_is_logged_at_its_simulated_time(recording):
    path, _ = recording
    for record in read_messages(path):
        if 'header' in record.payload and record.topic != '/arena/markers':
            stamp = record.payload['header']['stamp']
            assert record.log_time_ns == stamp['sec'] * 10**9 + stamp['nanosec']


def test_the_same_episode_records_to_the_same_bytes(tmp_path):
    step = synthetic_contract_step(seed=3, num_robots=ROBOTS, step=2)
    files = []
    for folder in ('a', 'b'):  # the same name: rosbag2's metadata names the file
        path = tmp_path / folder / 'episode.mcap'
        files.append(record_steps(path, ROBOTS, [step]).read_bytes())
    assert files[0] == files[1]


def test_an_unfinished_recording_keeps_its_partial_name(tmp_path):
    path = tmp_path / 'run.mcap'
    with pytest.raises(RuntimeError):
        with RecordingWriter(path, contract_channels(1)):
            raise RuntimeError('interrupted')
    assert not path.exists()
    assert (tmp_path / 'run.mcap.partial').exists()


def test_writing_an_undeclared_topic_is_an_error(tmp_path):
    with RecordingWriter(tmp_path / 'run.mcap', contract_channels(1)) as writer:
        with pytest.raises(KeyError, match='/epuck_05/cmd_vel is not a channel'):
            writer.write('/epuck_05/cmd_vel', b'', 0, 0)


def test_a_graph_recorder_derives_the_transforms_the_batch_records(recording):
    path, _ = recording
    recorded = read_recording(path).messages
    poses = [m.data for m in recorded if m.topic == topics.TRACKING_POSES.name]
    transforms = [m.data for m in recorded if m.topic == topics.TF.name]
    assert [transforms_from_poses(data) for data in poses] == transforms
