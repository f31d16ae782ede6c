"""Reads an MCAP recording back as raw messages with their channels: the one reading path.

Replay, `--info`, `--render`, `episode_recording.read_messages` and the tests all go through
`read_recording`.

Pure (the mcap library only): what a topic is and when each message was logged; turning the
bytes back into payloads is `cdr`'s job. The file is read front to back, record
by record, so an unfinished (`.partial`), truncated or corrupted recording still gives every
message before the damage, together with a line saying what is wrong. A chunk is opened only
if its declared size is within `MAX_CHUNK_BYTES` (and the recording's `MAX_DECOMPRESSED_BYTES`),
and its decompression stops at that size whatever the compressed data claims, so a small
hostile file cannot take the machine's memory.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
import io
import os
from pathlib import Path
import struct
from typing import BinaryIO, Iterator, Mapping

import lz4.frame
from mcap.exceptions import EndOfFile, McapError
from mcap.records import Channel, Chunk, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk, StreamReader
import yaml
import zstandard

MAX_CHUNK_BYTES = 64 << 20
"""Largest decompressed chunk read (64 MiB; rosbag2 and our writer make chunks of 1-4 MiB)."""
MAX_DECOMPRESSED_BYTES = 1 << 30
"""Most bytes a recording's chunks may decompress to in all (1 GiB)."""
MAX_QOS_DEPTH = 1_000_000
"""Deepest recorded publisher history replayed (a whole 3600 s episode is 36 000 steps)."""
_DECOMPRESS_STEP = 1 << 20

_READ_ERRORS = (McapError, ValueError, EOFError, OSError, struct.error, MemoryError,
                zstandard.ZstdError, RuntimeError, yaml.YAMLError, UnicodeDecodeError)


class RecordingError(ValueError):
    """A file that is not a readable ROS 2 MCAP recording. Names the file and the problem."""


@dataclass(frozen=True)
class RecordedChannel:
    """One topic of a recording.

    Attributes:
        topic: absolute topic name.
        type_name: 'pkg/msg/Type'.
        reliable: the recorded publisher was reliable (else best effort).
        transient_local: the recorded publisher kept its last messages for late joiners.
        depth: the recorded history depth (at least 1).
    """

    topic: str
    type_name: str
    reliable: bool
    transient_local: bool
    depth: int


@dataclass(frozen=True)
class RawMessage:
    """One recorded message: its topic, log time and CDR bytes."""

    topic: str
    log_time_ns: int
    data: bytes


@dataclass(frozen=True)
class Recording:
    """Everything readable in one recording.

    Attributes:
        path: the file read.
        profile: the MCAP header profile ('ros2' for rosbag2 and our recordings).
        channels: every channel, in channel-id order.
        messages: every readable message, in log-time order (ties in file order).
        metadata: the metadata records, by name (batch recordings write 'maple_design').
        problem: one line saying why the file is incomplete, or None for a whole file.
    """

    path: Path
    profile: str
    channels: tuple[RecordedChannel, ...]
    messages: tuple[RawMessage, ...]
    metadata: Mapping[str, Mapping[str, str]] = field(default_factory=dict)
    problem: str | None = None


class ChunkSizeError(ValueError):
    """A chunk that would decompress beyond the bounds (named in the message)."""


def _decompressed(chunk: Chunk, limit: int) -> bytes:
    """The chunk's records, decompressed to at most `limit` bytes (checked while expanding)."""
    if chunk.compression == 'zstd':
        reader = zstandard.ZstdDecompressor().stream_reader(io.BytesIO(chunk.data))
        parts, size = [], 0
        while size <= limit and (part := reader.read(_DECOMPRESS_STEP)):
            parts.append(part)
            size += len(part)
        data = b''.join(parts)
    elif chunk.compression == 'lz4':
        data = lz4.frame.LZ4FrameDecompressor().decompress(chunk.data, max_length=limit + 1)
    elif chunk.compression == '':
        data = chunk.data
    else:
        raise ValueError(f'unknown chunk compression {chunk.compression[:20]!r}')
    if len(data) > limit:
        raise ChunkSizeError(f'a chunk expands beyond {limit} bytes')
    return data


def _records(stream: BinaryIO) -> Iterator[object]:
    """The records of `stream`, chunks opened with their decompressed size bounded first."""
    budget = MAX_DECOMPRESSED_BYTES
    reader = StreamReader(stream, emit_chunks=True, validate_crcs=True,
                          record_size_limit=MAX_DECOMPRESSED_BYTES)
    for record in reader.records:
        if not isinstance(record, Chunk):
            yield record
            continue
        if record.uncompressed_size > min(MAX_CHUNK_BYTES, budget):
            raise ChunkSizeError(f'a chunk of {record.uncompressed_size} bytes decompressed, '
                                 f'more than the {MAX_CHUNK_BYTES} bytes a chunk may hold, or '
                                 f'the {MAX_DECOMPRESSED_BYTES} of a recording')
        data = _decompressed(record, record.uncompressed_size)
        budget -= len(data)
        yield from breakup_chunk(dataclasses.replace(record, compression='', data=data),
                                 validate_crc=True)


def _qos_of(metadata: Mapping[str, str]) -> tuple[bool, bool, int]:
    text = metadata.get('offered_qos_profiles', '')
    try:
        profiles = yaml.safe_load(text[:4096]) if text else None
    except yaml.YAMLError:
        profiles = None
    if not isinstance(profiles, list) or not profiles or not isinstance(profiles[0], dict):
        return True, False, 10
    profile = profiles[0]
    reliability, durability = str(profile.get('reliability')), str(profile.get('durability'))
    return (reliability in ('reliable', '1'), durability in ('transient_local', '1'),
            max(1, int(profile.get('depth', 10) or 10)))


class _Scan:
    """The records of one front-to-back pass, gathered as they are read."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.profile = ''
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, RecordedChannel] = {}
        self.messages: list[RawMessage] = []
        self.metadata: dict[str, dict[str, str]] = {}
        self.finished = False

    def take(self, record: object) -> None:
        """Keep what `record` contributes to the recording."""
        if isinstance(record, Message):
            channel = self.channels.get(record.channel_id)
            if channel is None:
                raise RecordingError(f'{self.path}: a message of undeclared channel '
                                     f'{record.channel_id}')
            self.messages.append(RawMessage(channel.topic, record.log_time, bytes(record.data)))
        elif isinstance(record, Channel):
            self.channels[record.id] = self._channel(record)
        elif isinstance(record, Schema):
            self.schemas[record.id] = record
        elif isinstance(record, Metadata):
            self.metadata[record.name] = dict(record.metadata)
        elif isinstance(record, Header):
            self.profile = record.profile
        elif isinstance(record, Footer):
            self.finished = True

    def _channel(self, channel: Channel) -> RecordedChannel:
        schema = self.schemas.get(channel.schema_id)
        if schema is None or schema.encoding != 'ros2msg' or channel.message_encoding != 'cdr':
            raise RecordingError(f'{self.path}: topic {channel.topic[:80]} is not a ROS 2 '
                                 '(ros2msg/cdr) channel')
        reliable, latched, depth = _qos_of(dict(channel.metadata))
        if depth > MAX_QOS_DEPTH:
            raise RecordingError(f'{self.path}: topic {channel.topic[:80]} has a QoS depth of '
                                 f'{depth}, more than the {MAX_QOS_DEPTH} replay keeps')
        return RecordedChannel(channel.topic, schema.name, reliable, latched, depth)


def _open(path: Path) -> BinaryIO:
    try:
        return open(path, 'rb')  # noqa: SIM115 - closed by the caller's with block
    except FileNotFoundError as error:
        partial = path.with_name(path.name + '.partial')
        hint = f' (an unfinished one is at {partial})' if partial.exists() else ''
        raise RecordingError(f'{path}: no such recording{hint}') from error
    except OSError as error:
        raise RecordingError(f'{path}: cannot be read ({error})') from error


def _describe(error: BaseException) -> str:
    if isinstance(error, (EndOfFile, EOFError)):
        return 'it ends in the middle of a record'
    text = str(error).strip()
    return f'{type(error).__name__}: {text}' if text else type(error).__name__


def _damage(scan: _Scan, error: BaseException | None) -> str | None:
    read = f'{len(scan.messages)} messages are readable'
    if error is not None:
        return f'{scan.path}: truncated or corrupted ({_describe(error)}); {read}'
    if not scan.finished:
        return f'{scan.path}: unfinished (it ends without a summary); {read}'
    return None


def _scan_records(stream: BinaryIO, scan: _Scan) -> BaseException | None:
    """Read records into `scan` up to the end or the damage; return the damage, if any.

    A file that stops cleanly between two records (an unfinished recording) is not damaged.
    """
    size, boundary = os.fstat(stream.fileno()).st_size, 0
    try:
        for record in _records(stream):
            scan.take(record)
            boundary = stream.tell()
    except _READ_ERRORS as error:
        if not scan.profile and not scan.channels:
            raise RecordingError(f'{scan.path}: not a readable MCAP file '
                                 f'({_describe(error)})') from error
        return None if isinstance(error, EndOfFile) and boundary == size else error
    return None


def read_recording(path: Path) -> Recording:
    """Read every readable record of the recording at `path`, front to back.

    Raises:
        RecordingError: if the file is missing, not MCAP at all (nothing readable), or holds a
            channel that is not ROS 2 (ros2msg/cdr).
    """
    path = Path(path)
    scan = _Scan(path)
    with _open(path) as stream:
        failure = _scan_records(stream, scan)
    messages = sorted(scan.messages, key=lambda message: message.log_time_ns)
    return Recording(path, scan.profile, tuple(scan.channels[key] for key in sorted(
        scan.channels)), tuple(messages), scan.metadata, _damage(scan, failure))


def replay_offsets_s(log_times_ns: list[int], rate: float) -> list[float]:
    """Return when to publish each message, in seconds after the first, at `rate` x speed."""
    if rate <= 0.0:
        raise ValueError(f'rate must be positive, got {rate}')
    if not log_times_ns:
        return []
    start = log_times_ns[0]
    return [(time_ns - start) / 1e9 / rate for time_ns in log_times_ns]
