"""Hostile files for the command table: what a careless or hostile user hands the commands."""

from __future__ import annotations

from dataclasses import asdict
import json
from pathlib import Path

from mcap.data_stream import RecordBuilder
from mcap.records import Chunk, DataEnd, Footer, Header
import zstandard

from maple_design.design.run_folder import RunConfig
from maple_design.recording.mcap_file import ChannelSpec, RecordingWriter

MCAP_MAGIC = b'\x89MCAP0\r\n'
CHOCOLATE_GRAMMAR_LINE = 'S0 "--s0 " c (0, 1)'
ALIAS_BOMB = ''.join(f'{name}: &{name} [{", ".join([f"*{previous}"] * 9)}]\n'
                     for previous, name in zip('abcdef', 'bcdefg', strict=True))
ALIAS_BOMB = 'a: &a [x, x, x, x, x, x, x, x, x]\n' + ALIAS_BOMB


def write(folder: Path, name: str, content: str | bytes) -> Path:
    """Write `content` to `folder/name` (text as UTF-8); return the path."""
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(content, str):
        content = content.encode('utf-8')
    path.write_bytes(content)
    return path


def chunk_bomb(path: Path, expanded_bytes: int, claimed_bytes: int) -> Path:
    """An MCAP file of one zstd chunk of zeros that expands to `expanded_bytes`.

    The chunk's record claims `claimed_bytes` uncompressed: the truth, a lie below it, or a
    size no reader should allocate.
    """
    compressor = zstandard.ZstdCompressor(level=19)
    data = compressor.compress(b'\x00' * expanded_bytes)
    builder = RecordBuilder()
    builder.write(MCAP_MAGIC)
    Header(profile='ros2', library='hostile').write(builder)
    Chunk(compression='zstd', data=data, message_end_time=0, message_start_time=0,
          uncompressed_crc=0, uncompressed_size=claimed_bytes).write(builder)
    DataEnd(data_section_crc=0).write(builder)
    Footer(summary_start=0, summary_offset_start=0, summary_crc=0).write(builder)
    builder.write(MCAP_MAGIC)
    path.write_bytes(builder.end())
    return path


def chatter_recording(path: Path) -> Path:
    """A valid recording of a topic no Maple command draws: /chatter, std_msgs/msg/String."""
    qos = '- history: 1\n  depth: 10\n  reliability: 1\n  durability: 2\n'
    channel = ChannelSpec('/chatter', 'std_msgs/msg/String', 'string data\n', qos,
                          'RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18')
    with RecordingWriter(path, [channel]) as writer:
        for step in range(20):
            writer.write('/chatter', b'\x00\x01\x00\x00\x06\x00\x00\x00hello\x00',
                         step * 10**8, step * 10**8)
    return path


def run_folder(folder: Path, edits: dict[str, object] | None = None,
               raw: str | None = None) -> Path:
    """A run folder whose config.json is a valid one edited by `edits`, or the text `raw`."""
    folder.mkdir(parents=True, exist_ok=True)
    config = asdict(RunConfig('chocolate', 'aggregation', 2000, 1, post_eval=2,
                              record_count=0))
    config.update(edits or {})
    (folder / 'config.json').write_text(json.dumps(config) if raw is None else raw)
    return folder


def flipped(source: Path, target: Path, positions: tuple[int, ...]) -> Path:
    """`source` with the bytes at `positions` inverted."""
    data = bytearray(source.read_bytes())
    for position in positions:
        data[position] ^= 0xFF
    target.write_bytes(bytes(data))
    return target


