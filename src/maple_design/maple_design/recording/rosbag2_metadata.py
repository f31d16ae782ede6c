"""The `rosbag2` metadata record of an MCAP recording, as rosbag2 (Jazzy) writes it on closing.

rosbag2's MCAP storage writes one metadata record named 'rosbag2' whose `serialized_metadata`
is its bag metadata (version 9) in yaml-cpp's block layout (`YAML::Dump`): storage, duration,
start, message counts per topic with each topic's QoS and type hash, files and the ROS
distribution. `ros2 bag info` and `ros2 bag play` read it; Foxglove shows it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

METADATA_NAME = 'rosbag2'
METADATA_KEY = 'serialized_metadata'
METADATA_VERSION = 9
"""`rosbag2_storage::BagMetadata::version` in Jazzy."""
ROS_DISTRO = 'jazzy'
"""The distribution of the contract's message types (rosbag2 writes $ROS_DISTRO; a fixed value
keeps recordings byte-reproducible)."""
STORAGE_IDENTIFIER = 'mcap'
SERIALIZATION_FORMAT = 'cdr'


@dataclass(frozen=True)
class TopicSummary:
    """One recorded topic as the bag metadata lists it.

    Attributes:
        name: absolute topic name.
        type_name: 'pkg/msg/Type'.
        qos_yaml: `offered_qos_profiles` as `schemas.qos_to_yaml` writes it.
        type_hash: 'RIHS01_...'.
        message_count: messages recorded on the topic.
    """

    name: str
    type_name: str
    qos_yaml: str
    type_hash: str
    message_count: int


def _indented(text: str, spaces: int) -> str:
    return '\n'.join(' ' * spaces + line for line in text.splitlines())


def _topic_lines(topic: TopicSummary) -> str:
    return (f'  - topic_metadata:\n'
            f'      name: {topic.name}\n'
            f'      type: {topic.type_name}\n'
            f'      serialization_format: {SERIALIZATION_FORMAT}\n'
            f'      offered_qos_profiles:\n{_indented(topic.qos_yaml, 8)}\n'
            f'      type_description_hash: {topic.type_hash}\n'
            f'    message_count: {topic.message_count}')


def bag_metadata_yaml(file_name: str, topics: Sequence[TopicSummary], starting_time_ns: int,
                      duration_ns: int) -> str:
    """Return the `serialized_metadata` of a one-file recording.

    Args:
        file_name: the recording's file name (its path relative to the bag).
        topics: every channel, in channel order.
        starting_time_ns: log time of the first message, nanoseconds.
        duration_ns: from the first to the last message's log time, nanoseconds.
    """
    count = sum(topic.message_count for topic in topics)
    listed = ('\n' + '\n'.join(_topic_lines(topic) for topic in topics)) if topics else ' []'
    return (f'version: {METADATA_VERSION}\n'
            f'storage_identifier: {STORAGE_IDENTIFIER}\n'
            f'duration:\n  nanoseconds: {duration_ns}\n'
            f'starting_time:\n  nanoseconds_since_epoch: {starting_time_ns}\n'
            f'message_count: {count}\n'
            f'topics_with_message_count:{listed}\n'
            'compression_format: ""\n'
            'compression_mode: ""\n'
            f'relative_file_paths:\n  - {file_name}\n'
            f'files:\n  - path: {file_name}\n'
            f'    starting_time:\n      nanoseconds_since_epoch: {starting_time_ns}\n'
            f'    duration:\n      nanoseconds: {duration_ns}\n'
            f'    message_count: {count}\n'
            'custom_data: ~\n'
            f'ros_distro: {ROS_DISTRO}')
