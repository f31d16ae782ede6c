"""The `rosbag2` metadata record is rosbag2's bag metadata (version 9) in yaml-cpp's layout."""

from __future__ import annotations

import yaml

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
