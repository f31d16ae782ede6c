"""Writes serialized ROS 2 messages to an MCAP file laid out as rosbag2's MCAP storage lays it out.

Profile `ros2`; one schema per message type (encoding `ros2msg`, the `.msg` text with its
dependencies) and one channel per topic (message encoding `cdr`, `offered_qos_profiles` and
`topic_type_hash` in its metadata); on closing, the `rosbag2` metadata record (see
`rosbag2_metadata`); chunked, compressed, indexed and CRC-checked by the mcap library. The file is
written under a `.partial` name and renamed when complete, so an interrupted run never leaves
a file that looks finished.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import BinaryIO, Mapping, Sequence

from mcap.writer import CompressionType, Writer

from maple_design.recording.rosbag2_metadata import (
    bag_metadata_yaml,
    METADATA_KEY,
    METADATA_NAME,
    TopicSummary,
)

PROFILE = 'ros2'
SCHEMA_ENCODING = 'ros2msg'
MESSAGE_ENCODING = 'cdr'
LIBRARY = 'maple_design'


@dataclass(frozen=True)
class ChannelSpec:
    """One recorded topic.

    Attributes:
        topic: absolute topic name.
        type_name: the message type as rosbag2 names it ('sensor_msgs/msg/PointCloud2').
        definition: the `ros2msg` schema text (the type's .msg and its dependencies).
        qos_yaml: the publisher's QoS as rosbag2 serialises `offered_qos_profiles`.
        type_hash: the type's RIHS01 hash, rosbag2's `topic_type_hash`.
    """

    topic: str
    type_name: str
    definition: str
    qos_yaml: str
    type_hash: str


class RecordingWriter:
    """An MCAP file being written; use as a context manager, or call `close()`."""

    def __init__(self, path: Path, channels: Sequence[ChannelSpec],
                 metadata: Mapping[str, str] | None = None) -> None:
        """Open `path` (written as `<path>.partial` until closed) and declare every channel."""
        self.path = Path(path)
        self._partial = self.path.with_name(self.path.name + '.partial')
        self._partial.parent.mkdir(parents=True, exist_ok=True)
        self._stream: BinaryIO = open(self._partial, 'wb')  # noqa: SIM115 - closed in close()
        self._writer = Writer(self._stream, compression=CompressionType.ZSTD)
        self._writer.start(profile=PROFILE, library=LIBRARY)
        self._specs = tuple(channels)
        self._channels = self._declare(channels)
        self._counts = dict.fromkeys(self._channels, 0)
        self._sequence = 0
        self._first_ns: int | None = None
        self._last_ns = 0
        if metadata:
            self._writer.add_metadata('maple_design', dict(metadata))

    def _declare(self, channels: Sequence[ChannelSpec]) -> dict[str, int]:
        schemas: dict[str, int] = {}
        ids = {}
        for channel in channels:
            if channel.type_name not in schemas:
                schemas[channel.type_name] = self._writer.register_schema(
                    name=channel.type_name, encoding=SCHEMA_ENCODING,
                    data=channel.definition.encode())
            ids[channel.topic] = self._writer.register_channel(
                topic=channel.topic, message_encoding=MESSAGE_ENCODING,
                schema_id=schemas[channel.type_name],
                metadata={'offered_qos_profiles': channel.qos_yaml,
                          'topic_type_hash': channel.type_hash})
        return ids

    def write(self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int) -> None:
        """Append one serialized (CDR) message of a declared topic."""
        channel = self._channels.get(topic)
        if channel is None:
            raise KeyError(f'{topic} is not a channel of {self.path}')
        self._writer.add_message(channel_id=channel, log_time=log_time_ns, data=data,
                                 publish_time=publish_time_ns, sequence=self._sequence)
        self._sequence += 1
        self._counts[topic] += 1
        self._first_ns = log_time_ns if self._first_ns is None else min(self._first_ns,
                                                                        log_time_ns)
        self._last_ns = max(self._last_ns, log_time_ns)

    def _bag_metadata(self) -> str:
        first = self._first_ns or 0
        summaries = [TopicSummary(spec.topic, spec.type_name, spec.qos_yaml, spec.type_hash,
                                  self._counts[spec.topic]) for spec in self._specs]
        return bag_metadata_yaml(self.path.name, summaries, first,
                                 max(0, self._last_ns - first))

    def close(self) -> None:
        """Write the summary and index, and give the file its final name."""
        if self._stream.closed:
            return
        self._writer.add_metadata(METADATA_NAME, {METADATA_KEY: self._bag_metadata()})
        self._writer.finish()
        self._stream.close()
        self._partial.replace(self.path)

    def abandon(self) -> None:
        """Stop without finishing: the partial file stays, under its `.partial` name."""
        self._stream.close()

    def __enter__(self) -> RecordingWriter:
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None,
                 trace: TracebackType | None) -> None:
        if kind is None:
            self.close()
        else:
            self.abandon()
