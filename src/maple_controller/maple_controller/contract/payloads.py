"""Every topic's message as a message-shaped dict (a payload), built from core values and back.

A payload names the message's fields as the `.msg` does, nested dicts for nested messages, so
the nodes turn it into an rclpy message (`maple_controller.ros.conversions`) and the recorder
encodes it to CDR (`maple_design.recording`) from the same function: both paths publish
identical fields. Named in pairs (`readings_to_payloads` / `payloads_to_readings`, ...). Every
conversion is exact: the float64 values the core holds are the float64 fields, so a value that
crosses DDS arrives bit for bit. Headings are the one exception: a yaw travels as a quaternion
and comes back within a few units in the last place.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from types import MappingProxyType
from typing import Any, Mapping, Sequence

import numpy as np

from maple_controller.contract.topics import robot_frame
from maple_controller.reference_model import (
    CONTROL_PERIOD_S,
    GROUND_SENSOR_OFFSETS_M,
    LABEL_ANGLES_RAD,
    RAB_RANGE_OFFSET_CM,
    SENSOR_RING_RADIUS_M,
    SensorReadings,
    WheelCommand,
)

Payload = Mapping[str, Any]
"""A message as a dict: field name to value, nested payloads for nested messages."""

NANOSECONDS_PER_STEP = round(CONTROL_PERIOD_S * 1e9)
_NANOSECONDS_PER_SECOND = 10**9
_FLOAT64, _UINT32 = 8, 6  # sensor_msgs/PointField datatypes

_VALUE_DTYPE = np.dtype([('x', '<f8'), ('y', '<f8'), ('value', '<f8')])
_RAB_DTYPE = np.dtype([
    ('x', '<f8'), ('y', '<f8'), ('range', '<f8'), ('bearing', '<f8'), ('sender', '<u4'),
])
_POINT_FIELD_TYPES = MappingProxyType({'f8': _FLOAT64, 'u4': _UINT32})

_RING_XY = np.array(
    [[SENSOR_RING_RADIUS_M * math.cos(a), SENSOR_RING_RADIUS_M * math.sin(a)]
     for a in LABEL_ANGLES_RAD])
_GROUND_XY = np.array(GROUND_SENSOR_OFFSETS_M)


class MessageError(ValueError):
    """A message that does not follow the topic contract. Names the topic and the field."""


@dataclass(frozen=True)
class RobotSensorPayloads:
    """One robot's four sensor messages of one control step (payloads or rclpy messages)."""

    proximity: Any
    light: Any
    ground: Any
    range_and_bearing: Any


# --- time ------------------------------------------------------------------------------------

def step_to_time_ns(step: int) -> int:
    """Return the simulated time of control step `step` (step x 0.1 s), in nanoseconds."""
    if step < 0:
        raise ValueError(f'step must be non-negative, got {step}')
    return step * NANOSECONDS_PER_STEP


def step_to_stamp(step: int) -> Payload:
    """Return the builtin_interfaces/Time payload of control step `step`."""
    seconds, nanoseconds = divmod(step_to_time_ns(step), _NANOSECONDS_PER_SECOND)
    return {'sec': seconds, 'nanosec': nanoseconds}


def stamp_to_step(sec: int, nanosec: int, topic: str = 'stamp') -> int:
    """Return the control step of a stamp, which must be a whole number of 0.1 s steps."""
    step, remainder = divmod(sec * _NANOSECONDS_PER_SECOND + nanosec, NANOSECONDS_PER_STEP)
    if remainder or step < 0:
        raise MessageError(f'{topic}: stamp {sec}.{nanosec:09d} s is not a whole control step')
    return step


def step_to_clock(step: int) -> Payload:
    """Return the /clock payload of control step `step`."""
    return {'clock': step_to_stamp(step)}


def header(step: int, frame: str) -> Payload:
    """Return the std_msgs/Header payload stamped with control step `step`, in `frame`."""
    return {'stamp': step_to_stamp(step), 'frame_id': frame}


# --- point clouds ----------------------------------------------------------------------------

def _cloud(points: np.ndarray, frame: str, step: int) -> Payload:
    fields = [
        {'name': name, 'offset': offset, 'datatype': _POINT_FIELD_TYPES[dtype.str[1:]],
         'count': 1}
        for name, (dtype, offset) in points.dtype.fields.items()
    ]
    return {'header': header(step, frame), 'height': 1, 'width': len(points), 'fields': fields,
            'is_bigendian': False, 'point_step': points.dtype.itemsize,
            'row_step': points.dtype.itemsize * len(points), 'data': points.tobytes(),
            'is_dense': True}


def _points(payload: Payload, dtype: np.dtype, topic: str) -> np.ndarray:
    expected = [
        (name, offset, _POINT_FIELD_TYPES[field_dtype.str[1:]])
        for name, (field_dtype, offset) in dtype.fields.items()
    ]
    fields = payload['fields']
    found = [(f['name'], f['offset'], f['datatype']) for f in fields]
    if found != expected or any(f['count'] != 1 for f in fields):
        raise MessageError(f'{topic}: fields {found} differ from the contract {expected}')
    if payload['is_bigendian'] or payload['height'] != 1 or payload['point_step'] != \
            dtype.itemsize:
        raise MessageError(f'{topic}: expected one little-endian row of {dtype.itemsize}-byte '
                           'points')
    data = bytes(payload['data'])
    if payload['row_step'] != payload['width'] * dtype.itemsize or \
            len(data) != payload['row_step']:
        raise MessageError(f'{topic}: data holds {len(data)} bytes, not {payload["width"]} '
                           'points')
    return np.frombuffer(data, dtype=dtype)


def _value_cloud(values: np.ndarray, xy: np.ndarray, frame: str, step: int) -> Payload:
    points = np.empty(len(values), dtype=_VALUE_DTYPE)
    points['x'], points['y'], points['value'] = xy[:, 0], xy[:, 1], values
    return _cloud(points, frame, step)


def _cloud_values(payload: Payload, count: int, topic: str) -> np.ndarray:
    points = _points(payload, _VALUE_DTYPE, topic)
    if len(points) != count:
        raise MessageError(f'{topic}: expected {count} points, got {len(points)}')
    return points['value']


def _rab_cloud(readings: SensorReadings, episode: int, robot: int, frame: str,
               step: int) -> Payload:
    senders = np.flatnonzero(readings.rab_received[episode, robot])
    ranges = readings.rab_range_cm[episode, robot, senders]
    bearings = readings.rab_bearing_rad[episode, robot, senders]
    distance_m = (ranges + RAB_RANGE_OFFSET_CM) / 100.0  # the peer's centre, for display
    points = np.empty(len(senders), dtype=_RAB_DTYPE)
    points['x'], points['y'] = distance_m * np.cos(bearings), distance_m * np.sin(bearings)
    points['range'], points['bearing'], points['sender'] = ranges, bearings, senders
    return _cloud(points, frame, step)


# --- RM1.1 readings --------------------------------------------------------------------------

def readings_to_payloads(readings: SensorReadings, episode: int, robot: int, step: int,
                         frame: str | None = None) -> RobotSensorPayloads:
    """Return the four sensor payloads (sensor_msgs/PointCloud2) of one robot of one episode.

    Args:
        readings: the batch value, (B, N, ...).
        episode: index into B.
        robot: index into N; also names the frame unless `frame` is given.
        step: the control step, which stamps every message.
        frame: frame id of the robot body (default: `topics.robot_frame(robot)`).

    Returns:
        The proximity, light, ground and range-and-bearing payloads.
    """
    frame = robot_frame(robot) if frame is None else frame
    return RobotSensorPayloads(
        proximity=_value_cloud(readings.proximity[episode, robot], _RING_XY, frame, step),
        light=_value_cloud(readings.light[episode, robot], _RING_XY, frame, step),
        ground=_value_cloud(readings.ground[episode, robot], _GROUND_XY, frame, step),
        range_and_bearing=_rab_cloud(readings, episode, robot, frame, step),
    )


def payloads_to_readings(robots_payloads: Sequence[RobotSensorPayloads],
                         num_senders: int) -> SensorReadings:
    """Return the (1, N, ...) readings of N robots from their sensor payloads.

    Args:
        robots_payloads: each robot's payloads, in robot order.
        num_senders: the swarm size S that range-and-bearing senders index into.

    Raises:
        MessageError: when a message breaks the contract (layout, point count, sender).
        ReadingsError: when a value is outside RM1.1, naming the field.
    """
    columns: dict[str, list[np.ndarray]] = {'proximity': [], 'light': [], 'ground': []}
    received = np.zeros((len(robots_payloads), num_senders), dtype=bool)
    ranges = np.zeros((len(robots_payloads), num_senders))
    bearings = np.zeros((len(robots_payloads), num_senders))
    for index, payloads in enumerate(robots_payloads):
        columns['proximity'].append(_cloud_values(payloads.proximity, 8, 'proximity'))
        columns['light'].append(_cloud_values(payloads.light, 8, 'light'))
        columns['ground'].append(_cloud_values(payloads.ground, 3, 'ground'))
        points = _points(payloads.range_and_bearing, _RAB_DTYPE, 'range_and_bearing')
        senders = points['sender'].astype(np.int64)
        if (senders >= num_senders).any() or len(np.unique(senders)) != len(senders):
            raise MessageError(f'range_and_bearing: senders {senders.tolist()} must be distinct '
                               f'robot indices below {num_senders}')
        received[index, senders] = True
        ranges[index, senders] = points['range']
        bearings[index, senders] = points['bearing']
    return SensorReadings(
        proximity=np.stack(columns['proximity'])[None],
        light=np.stack(columns['light'])[None],
        ground=np.stack(columns['ground'])[None],
        rab_received=received[None], rab_range_cm=ranges[None], rab_bearing_rad=bearings[None],
    )


# --- wheel commands --------------------------------------------------------------------------

def wheel_command_to_payloads(command: WheelCommand, episode: int, step: int,
                              first_robot: int = 0) -> list[Payload]:
    """Return one cmd_vel payload (geometry_msgs/TwistStamped) per robot of `episode`.

    The robots of `command` are robots `first_robot`, `first_robot` + 1, ... of the swarm
    (a node hosting one robot passes its own index), which names their frames. Each is
    stamped with `step`, the step of the readings it answers.
    """
    return [
        {'header': header(step, robot_frame(first_robot + robot)),
         'twist': {'linear': {'x': float(command.linear_m_s[episode, robot])},
                   'angular': {'z': float(command.angular_rad_s[episode, robot])}}}
        for robot in range(command.linear_m_s.shape[1])
    ]


def payloads_to_wheel_command(payloads: Sequence[Payload]) -> WheelCommand:
    """Return the (1, N) wheel command of N robots' cmd_vel payloads, in robot order.

    Raises:
        MessageError: when a message sets a velocity component a differential drive lacks.
        ReadingsError: when a derived wheel speed exceeds 0.12 m/s.
    """
    for payload in payloads:
        linear, angular = payload['twist']['linear'], payload['twist']['angular']
        if linear.get('y') or linear.get('z') or angular.get('x') or angular.get('y'):
            raise MessageError('cmd_vel: only twist.linear.x and twist.angular.z may be set')
    return WheelCommand(
        linear_m_s=np.array([[p['twist']['linear']['x'] for p in payloads]]),
        angular_rad_s=np.array([[p['twist']['angular']['z'] for p in payloads]]))
