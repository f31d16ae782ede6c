"""`replay --info`: a recording summarised in a few lines (topics, counts, duration, metadata).

Pure: works on the `Recording` read by `mcap_reading`, damaged or whole.
"""

from __future__ import annotations

from collections import Counter

import yaml

from maple_design.recording.mcap_reading import Recording
from maple_design.recording.rosbag2_metadata import METADATA_KEY, METADATA_NAME

METADATA_KEYS = ('mission', 'seed', 'software', 'profile')
"""The metadata batch recordings write, shown first and in this order."""


def duration_s(recording: Recording) -> float:
    """Return the time from the first to the last readable message, in seconds."""
    if not recording.messages:
        return 0.0
    return (recording.messages[-1].log_time_ns - recording.messages[0].log_time_ns) / 1e9


def _rosbag2_line(values: dict[str, str]) -> str:
    try:
        bag = yaml.safe_load(values.get(METADATA_KEY, '')) or {}
    except yaml.YAMLError:
        bag = {}
    if not isinstance(bag, dict):
        bag = {}
    return (f'metadata {METADATA_NAME}: version {bag.get("version", "?")}, '
            f'ROS {bag.get("ros_distro", "?")}, storage {bag.get("storage_identifier", "?")}, '
            f'{bag.get("message_count", "?")} messages')


def _metadata_lines(recording: Recording) -> list[str]:
    lines = []
    for name, values in recording.metadata.items():
        if name == METADATA_NAME:
            lines.append(_rosbag2_line(dict(values)))
            continue
        ordered = [key for key in METADATA_KEYS if key in values]
        ordered += sorted(key for key in values if key not in METADATA_KEYS)
        lines.append(f'metadata {name}:')
        lines += [f'  {key}: {values[key]}' for key in ordered]
    return lines or ['metadata: none (graph recordings name their episode in the file name)']


def _topic_lines(recording: Recording) -> list[str]:
    counts = Counter(message.topic for message in recording.messages)
    width = max((len(channel.topic) for channel in recording.channels), default=0)
    return [f'  {channel.topic:<{width}}  {channel.type_name}  {counts[channel.topic]}'
            for channel in recording.channels]


def recording_info(recording: Recording) -> str:
    """Return the summary `replay --info` prints: header, metadata, then one line per topic."""
    first = recording.messages[0].log_time_ns / 1e9 if recording.messages else 0.0
    lines = [f'{recording.path}: profile {recording.profile or "(none)"}, '
             f'{len(recording.messages)} messages on {len(recording.channels)} topics, '
             f'{duration_s(recording):.3f} s (from {first:.3f} s)']
    if recording.problem is not None:
        lines.append(f'problem: {recording.problem}')
    lines += _metadata_lines(recording)
    lines.append('topics (name, type, messages):')
    lines += _topic_lines(recording)
    return '\n'.join(lines)
