"""The contract's payloads as rclpy messages and back, for every node and for replay.

The values are the contract's (`maple_controller.contract.payloads` and `world_payloads`):
this module only turns a message-shaped dict into its generated message class and a message
into a dict, so a node publishes exactly the fields the recorder writes. The named pairs
(`readings_to_msgs` / `msgs_to_readings`, ...) are what the nodes call.
"""

from __future__ import annotations

import array
import functools
from types import MappingProxyType
from typing import Any, Mapping, Sequence

from builtin_interfaces.msg import Time
from geometry_msgs.msg import TwistStamped
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64
from visualization_msgs.msg import MarkerArray

from maple_controller.contract import payloads, world_payloads
from maple_controller.contract.markers import ArenaMarker
from maple_controller.contract.payloads import MessageError  # noqa: F401 - the nodes' names for them
from maple_controller.contract.payloads import RobotSensorPayloads as RobotSensorMessages
from maple_controller.reference_model import SensorReadings, WheelCommand
from maple_controller.ros.topics import message_class, PROXIMITY


def _field_class(field_type: str) -> type | None:
    """Return the message class of a field type ('std_msgs/Header', 'sequence<pkg/T, 5>')."""
    base = field_type.removeprefix('sequence<').split(',')[0].removesuffix('>')
    return message_class(base) if '/' in base else None


@functools.lru_cache(maxsize=None)
def _layout(msg_type: type) -> Mapping[str, type | None]:
    """Return each field of `msg_type` with its message class (None for primitives)."""
    return MappingProxyType({name: _field_class(kind) for name, kind
                             in msg_type.get_fields_and_field_types().items()})


def payload_to_msg(payload: Mapping[str, Any], msg_type: type) -> Any:
    """Return the `msg_type` message of a payload (fields it leaves out keep their defaults)."""
    layout = _layout(msg_type)
    values = {}
    for name, value in payload.items():
        nested = layout[name]
        if nested is None:
            values[name] = value
        elif isinstance(value, list):
            values[name] = [payload_to_msg(item, nested) for item in value]
        else:
            values[name] = payload_to_msg(value, nested)
    return msg_type(**values)


def msg_to_payload(msg: Any) -> dict[str, Any]:
    """Return the payload of an rclpy message: every field, nested messages as dicts."""
    payload = {}
    for name, nested in _layout(type(msg)).items():
        value = getattr(msg, name)
        if nested is not None:
            value = ([msg_to_payload(item) for item in value] if isinstance(value, list)
                     else msg_to_payload(value))
        elif isinstance(value, array.array):
            value = value.tobytes() if value.typecode == 'B' else value.tolist()
        payload[name] = value
    return payload


# --- time ------------------------------------------------------------------------------------

def step_to_stamp(step: int) -> Time:
    """Return the stamp of control step `step`: step x 0.1 s of simulated time."""
    return Time(**payloads.step_to_stamp(step))


def stamp_to_step(stamp: Time, topic: str = 'stamp') -> int:
    """Return the control step of `stamp`, which must be a whole number of 0.1 s steps."""
    return payloads.stamp_to_step(stamp.sec, stamp.nanosec, topic)


def step_to_clock(step: int) -> Clock:
    """Return the /clock message of control step `step`."""
    return Clock(clock=step_to_stamp(step))


def clock_to_step(msg: Clock) -> int:
    """Return the control step a /clock message announces."""
    return stamp_to_step(msg.clock, '/clock')


# --- RM1.1 readings and wheel commands -------------------------------------------------------

def readings_to_msgs(readings: SensorReadings, episode: int, robot: int, step: int,
                     frame: str | None = None) -> RobotSensorMessages:
    """Return the four sensor messages of robot `robot` of episode `episode`.

    Args, as `payloads.readings_to_payloads`: the batch readings (B, N, ...), the indices into
    B and N, the control step that stamps them, and the frame (default the robot's).
    """
    sensed = payloads.readings_to_payloads(readings, episode, robot, step, frame)
    cloud = PROXIMITY.msg_type
    return RobotSensorMessages(
        payload_to_msg(sensed.proximity, cloud), payload_to_msg(sensed.light, cloud),
        payload_to_msg(sensed.ground, cloud), payload_to_msg(sensed.range_and_bearing, cloud))


def msgs_to_readings(robots_msgs: Sequence[RobotSensorMessages],
                     num_senders: int) -> SensorReadings:
    """Return the (1, N, ...) readings of N robots from their sensor messages.

    Raises:
        MessageError: when a message breaks the contract (layout, point count, sender).
        ReadingsError: when a value is outside RM1.1, naming the field.
    """
    return payloads.payloads_to_readings(
        [RobotSensorMessages(msg_to_payload(m.proximity), msg_to_payload(m.light),
                             msg_to_payload(m.ground), msg_to_payload(m.range_and_bearing))
         for m in robots_msgs], num_senders)


def wheel_command_to_msgs(command: WheelCommand, episode: int, step: int,
                          first_robot: int = 0) -> list[TwistStamped]:
    """Return one cmd_vel message per robot of episode `episode`, stamped with `step`."""
    return [payload_to_msg(payload, TwistStamped) for payload in
            payloads.wheel_command_to_payloads(command, episode, step, first_robot)]


def msgs_to_wheel_command(msgs: Sequence[TwistStamped]) -> WheelCommand:
    """Return the (1, N) wheel command of N robots' cmd_vel messages, in robot order.

    Raises:
        MessageError: when a message sets a velocity component a differential drive lacks.
        ReadingsError: when a derived wheel speed exceeds 0.12 m/s.
    """
    return payloads.payloads_to_wheel_command([msg_to_payload(msg) for msg in msgs])


# --- score and arena markers -----------------------------------------------------------------

def score_to_msg(score: float) -> Float64:
    """Return the /tracking/score message."""
    return payload_to_msg(world_payloads.score_to_payload(score), Float64)


def msg_to_score(msg: Float64) -> float:
    """Return the score a /tracking/score message carries."""
    return world_payloads.payload_to_score(msg_to_payload(msg))


def markers_to_msg(markers: Sequence[ArenaMarker]) -> MarkerArray:
    """Return the /arena/markers message drawing `markers` in the arena frame."""
    return payload_to_msg(world_payloads.markers_to_payload(markers), MarkerArray)


def msg_to_markers(msg: MarkerArray) -> list[ArenaMarker]:
    """Return the arena markers of an /arena/markers message.

    Raises:
        MessageError: on a marker shape outside `MarkerShape`.
    """
    return world_payloads.payload_to_markers(msg_to_payload(msg))
