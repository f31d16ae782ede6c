"""Message payloads to CDR bytes and back, by the contract's `ros2msg` schemas, without ROS.

The CDR rclpy would send: the same fields, the same alignment (mcap-ros2-support's encoder,
which rosbag2 and Foxglove read; its padding bytes are zero, where rclpy leaves whatever the
buffer held). Decoding gives payloads as `maple_controller.contract.payloads` reads them.
"""

from __future__ import annotations

import functools
from typing import Any, Callable

from mcap.records import Schema
from mcap_ros2._dynamic import serialize_dynamic  # the encoder mcap_ros2.writer uses
from mcap_ros2.decoder import DecoderFactory

from maple_controller.contract.payloads import Payload
from maple_controller.contract.schemas import message_definition

Encoder = Callable[[Payload], bytes]
Decoder = Callable[[bytes], Payload]


@functools.lru_cache(maxsize=None)
def encoder(type_name: str) -> Encoder:
    """Return the CDR encoder of payloads of 'pkg/msg/Type' (fields left out are defaults)."""
    return serialize_dynamic(type_name, message_definition(type_name))[type_name]


def _payload(value: Any) -> Any:
    if hasattr(value, '__slots__'):
        return {name: _payload(getattr(value, name)) for name in value.__slots__}
    if isinstance(value, list):
        return [_payload(item) for item in value]
    return value


@functools.lru_cache(maxsize=None)
def decoder(type_name: str) -> Decoder:
    """Return the decoder of CDR messages of 'pkg/msg/Type' into payloads (every field)."""
    schema = Schema(id=0, name=type_name, encoding='ros2msg',
                    data=message_definition(type_name).encode())
    decode = DecoderFactory().decoder_for('cdr', schema)
    if decode is None:
        raise KeyError(f'{type_name}: no CDR decoder')
    return lambda data: _payload(decode(data))
