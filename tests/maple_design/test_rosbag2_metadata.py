"""The `rosbag2` metadata record is rosbag2's bag metadata (version 9) in yaml-cpp's layout."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st
import yaml

from maple_controller.contract.schemas import qos_to_yaml
from maple_controller.contract.topics import Qos
from maple_design.recording.rosbag2_metadata import bag_metadata_yaml, TopicSummary

QOS = '- history: unknown\n  depth: 0'


def test_the_layout_is_yaml_cpp_s_block_layout_of_rosbag2_s_fields():
    topic = TopicSummary('/tracking/score', 'std_msgs/msg/Float64', QOS, 'RIHS01_ab', 3)
    assert bag_metadata_yaml('run.mcap', [topic], 100, 200) == (
        'version: 9\n'
        'storage_identifier: mcap\n'
        'duration:\n  nanoseconds: 200\n'
        'starting_time:\n  nanoseconds_since_epoch: 100\n'
        'message_count: 3\n'
        'topics_with_message_count:\n'
        '  - topic_metadata:\n'
        '      name: /tracking/score\n'
        '      type: std_msgs/msg/Float64\n'
        '      serialization_format: cdr\n'
        '      offered_qos_profiles:\n'
        '        - history: unknown\n'
        '          depth: 0\n'
        '      type_description_hash: RIHS01_ab\n'
        '    message_count: 3\n'
        'compression_format: ""\n'
        'compression_mode: ""\n'
        'relative_file_paths:\n  - run.mcap\n'
        'files:\n  - path: run.mcap\n'
        '    starting_time:\n      nanoseconds_since_epoch: 100\n'
        '    duration:\n      nanoseconds: 200\n'
        '    message_count: 3\n'
        'custom_data: ~\n'
        'ros_distro: jazzy')


def test_a_recording_without_topics_lists_none():
    bag = yaml.safe_load(bag_metadata_yaml('empty.mcap', [], 0, 0))
    assert bag['topics_with_message_count'] == [] and bag['message_count'] == 0


summaries = st.builds(
    TopicSummary, name=st.from_regex(r'\A(/[a-z][a-z0-9_]{0,8}){1,3}\Z'),
    type_name=st.sampled_from(['std_msgs/msg/Float64', 'tf2_msgs/msg/TFMessage']),
    qos_yaml=st.builds(Qos, depth=st.integers(1, 100), reliable=st.booleans(),
                       transient_local=st.booleans()).map(qos_to_yaml),
    type_hash=st.from_regex(r'\ARIHS01_[0-9a-f]{64}\Z'),
    message_count=st.integers(0, 10**6))


@given(st.lists(summaries, max_size=5), st.integers(0, 2**62), st.integers(0, 2**40))
def test_the_record_reads_back_as_yaml_with_every_value(topics, start_ns, duration_ns):
    bag = yaml.safe_load(bag_metadata_yaml('run.mcap', topics, start_ns, duration_ns))
    assert bag['message_count'] == sum(topic.message_count for topic in topics)
    assert bag['starting_time']['nanoseconds_since_epoch'] == start_ns
    assert bag['duration']['nanoseconds'] == duration_ns
    assert [(entry['topic_metadata']['name'], entry['topic_metadata']['type'],
             entry['topic_metadata']['offered_qos_profiles'],
             entry['topic_metadata']['type_description_hash'], entry['message_count'])
            for entry in bag['topics_with_message_count']] == [
        (topic.name, topic.type_name, yaml.safe_load(topic.qos_yaml), topic.type_hash,
         topic.message_count) for topic in topics]
