"""Foxglove's own parsers and rosbags decode every message of a recording (issue 22).

The batch recorder on a synthetic episode here; a batch `--record` and a graph episode's
recorder node in tests/integration/test_recording_readers.py.
"""

from __future__ import annotations

from collections import Counter

from mcap.reader import make_reader
import pytest
import yaml

from maple_controller.contract import topics
from maple_controller.contract.schemas import qos_to_yaml, TYPE_HASHES
from maple_design.recording.mcap_reading import read_recording
from support.recording_readers import (
    clouds_without_a_transform_to_the_arena,
    foxglove_decoded,
    rosbags_decoded,
)
from support.recordings import record_steps, synthetic_steps

ROBOTS, STEPS = 3, 4


@pytest.fixture(scope='module')
def recording(tmp_path_factory):
    path = tmp_path_factory.mktemp('readers') / 'episode.mcap'
    return record_steps(path, ROBOTS, synthetic_steps(6, ROBOTS, STEPS), {'mission': 'test'})


def our_counts(path):
    return dict(Counter(message.topic for message in read_recording(path).messages))


@pytest.mark.parametrize('reader', [foxglove_decoded, rosbags_decoded],
                         ids=['foxglove', 'rosbags'])
def test_another_reader_decodes_every_message_of_every_topic(recording, reader):
    decoded = reader(recording)
    assert decoded['counts'] == our_counts(recording)
    assert set(decoded['counts']) == {name for name, _ in topics.recorded_topics(ROBOTS)}


@pytest.mark.parametrize('reader', [foxglove_decoded, rosbags_decoded],
                         ids=['foxglove', 'rosbags'])
def test_every_cloud_has_a_transform_to_the_arena_and_the_rest_is_in_it(recording, reader):
    decoded = reader(recording)
    assert len(decoded['clouds']) == STEPS * ROBOTS * 4
    assert clouds_without_a_transform_to_the_arena(decoded) == []
    assert decoded['frames'] == {'/arena/markers': ['arena'], '/tracking/poses': ['arena']}


def test_channels_carry_qos_and_type_hash_as_rosbag2_writes_them(recording):
    with open(recording, 'rb') as stream:
        summary = make_reader(stream).get_summary()
    for channel in summary.channels.values():
        schema = summary.schemas[channel.schema_id]
        assert channel.metadata['topic_type_hash'] == TYPE_HASHES[schema.name]
    by_topic = {channel.topic: channel for channel in summary.channels.values()}
    assert by_topic['/tracking/score'].metadata['offered_qos_profiles'] == \
        qos_to_yaml(topics.SCORE_QOS)


def test_the_rosbag2_metadata_record_is_what_rosbag2_writes_on_closing(recording):
    with open(recording, 'rb') as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        records = {record.name: record for record in reader.iter_metadata()}
    bag = yaml.safe_load(records['rosbag2'].metadata['serialized_metadata'])
    statistics = summary.statistics
    assert bag['version'] == 9 and bag['storage_identifier'] == 'mcap'
    assert bag['ros_distro'] == 'jazzy'
    assert bag['message_count'] == statistics.message_count
    assert bag['starting_time'] == {'nanoseconds_since_epoch': statistics.message_start_time}
    assert bag['duration'] == {
        'nanoseconds': statistics.message_end_time - statistics.message_start_time}
    assert bag['relative_file_paths'] == ['episode.mcap']
    assert bag['files'] == [{'path': 'episode.mcap', 'starting_time': bag['starting_time'],
                             'duration': bag['duration'],
                             'message_count': statistics.message_count}]
    channels = {channel.topic: channel for channel in summary.channels.values()}
    for entry in bag['topics_with_message_count']:
        topic = entry['topic_metadata']
        channel = channels[topic['name']]
        assert entry['message_count'] == statistics.channel_message_counts[channel.id]
        assert topic['type'] == summary.schemas[channel.schema_id].name
        assert topic['serialization_format'] == 'cdr'
        assert topic['type_description_hash'] == channel.metadata['topic_type_hash']
        assert topic['offered_qos_profiles'] == \
            yaml.safe_load(channel.metadata['offered_qos_profiles'])
    assert len(bag['topics_with_message_count']) == len(channels)
