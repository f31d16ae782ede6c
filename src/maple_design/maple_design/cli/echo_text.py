"""A message as `ros2 topic echo` prints it: YAML of its fields, then a line '---'.

The conversion rules of rosidl_runtime_py's `message_to_yaml` (which ros2topic's `echo` uses,
and which the PyPI wheels do not ship): fields in declaration order, arrays as lists, a
string or sequence longer than `truncate_length` cut and ended by '...', `bytes` as text.
Pure: a message is anything with `__slots__` (rclpy's generated classes) or a mapping.
"""

from __future__ import annotations

import array
from dataclasses import dataclass
import sys
from typing import Any, Mapping

import numpy as np
import yaml

DEFAULT_TRUNCATE_LENGTH = 128
"""ros2topic's default `--truncate-length`."""
SEPARATOR = '---'


@dataclass(frozen=True)
class EchoOptions:
    """How `ros2 topic echo` abbreviates a message.

    Attributes:
        truncate_length: longest string or sequence shown whole (None: everything).
        no_arr: show sequences as their type and length only.
        no_str: show strings as their length only.
        flow_style: YAML flow style (one line per message).
    """

    truncate_length: int | None = DEFAULT_TRUNCATE_LENGTH
    no_arr: bool = False
    no_str: bool = False
    flow_style: bool = False


def _fields(message: Any) -> list[tuple[str, Any]]:
    if isinstance(message, Mapping):
        return list(message.items())
    return [(slot.lstrip('_'), getattr(message, slot)) for slot in message.__slots__
            if not slot.startswith('_check')]


def _sequence(value: Any, options: EchoOptions) -> Any:
    items = list(value)
    if options.no_arr:
        return f'<sequence length: {len(items)}>'
    limit = options.truncate_length
    if limit is not None and len(items) > limit:
        return [_value(item, options) for item in items[:limit]] + ['...']
    return [_value(item, options) for item in items]


def _text(value: str, options: EchoOptions) -> str:
    if options.no_str:
        return f'<string length: <{len(value)}>>'
    limit = options.truncate_length
    return value[:limit] + '...' if limit is not None and len(value) > limit else value


def _value(value: Any, options: EchoOptions) -> Any:
    if isinstance(value, (bytes, bytearray)):
        return _text(''.join(chr(byte) for byte in value), options)
    if isinstance(value, str):
        return _text(value, options)
    if isinstance(value, (array.array, list, tuple, np.ndarray)):
        return _sequence(value, options)
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Mapping) or hasattr(value, '__slots__'):
        return message_fields(value, options)
    return value


def message_fields(message: Any, options: EchoOptions) -> dict[str, Any]:
    """Return the fields of `message` as plain values, abbreviated as `options` say."""
    return {name: _value(value, options) for name, value in _fields(message)}


def echo_text(message: Any, options: EchoOptions) -> str:
    """Return what `ros2 topic echo` prints for one message, the '---' line included."""
    text = yaml.safe_dump(message_fields(message, options), allow_unicode=True,
                          width=sys.maxsize, default_flow_style=options.flow_style,
                          sort_keys=False)
    return f'{text}{SEPARATOR}\n'
