"""The world's topics as message-shaped dicts: tracked poses, the score and the arena markers.

The companions of `payloads` for the topics the world publishes (the same `Payload` dicts,
the same exactness). Poses go as plain arrays: the validated value is the world's
(`maple_sim.poses.RobotPoses`), which the contract needs not know.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from maple_controller.contract.markers import ArenaMarker, MarkerShape
from maple_controller.contract.payloads import header, MessageError, Payload
from maple_controller.contract.topics import ARENA_FRAME, robot_frame
from maple_controller.validation import ReadingsError

_MARKER_ADD = 0  # visualization_msgs/Marker.ADD


def poses_to_payload(position_m: NDArray[np.float64], yaw_rad: NDArray[np.float64],
                     step: int) -> Payload:
    """Return the /tracking/poses payload (geometry_msgs/PoseArray) of one episode.

    Args:
        position_m: (N, 2) float64, every robot's centre in the arena frame, metres.
        yaw_rad: (N,) float64, every robot's heading, radians.
        step: the control step, which stamps the message.
    """
    poses = [
        {'position': {'x': float(x), 'y': float(y)},
         'orientation': {'z': math.sin(yaw / 2.0), 'w': math.cos(yaw / 2.0)}}
        for (x, y), yaw in zip(position_m, yaw_rad, strict=True)
    ]
    return {'header': header(step, ARENA_FRAME), 'poses': poses}


def poses_payload_to_transforms_payload(poses: Payload) -> Payload:
    """Return the /tf payload (tf2_msgs/TFMessage) of a /tracking/poses payload.

    The same poses, field for field, as transforms from the poses' frame (`ARENA_FRAME`) to
    `topics.robot_frame(robot)` in robot-index order, with the poses' stamp: every point cloud
    a robot publishes in its own frame then has a transform to the arena at its stamp.
    """
    stamp = poses['header']['stamp']
    frame = poses['header']['frame_id']
    transforms = [
        {'header': {'stamp': stamp, 'frame_id': frame}, 'child_frame_id': robot_frame(robot),
         'transform': {'translation': dict(pose['position']),
                       'rotation': dict(pose['orientation'])}}
        for robot, pose in enumerate(poses['poses'])
    ]
    return {'transforms': transforms}


def payload_to_poses(payload: Payload) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return (position_m (1, N, 2), yaw_rad (1, N)) of a /tracking/poses payload.

    Headings come back to within a few ulp, clipped to [-pi, pi].

    Raises:
        MessageError: when the poses are not in the arena frame.
    """
    frame = payload['header']['frame_id']
    if frame != ARENA_FRAME:
        raise MessageError(f"/tracking/poses: frame '{frame}' is not '{ARENA_FRAME}'")
    poses = payload['poses']
    position = np.array([[[p['position']['x'], p['position']['y']] for p in poses]])
    yaw = np.array([[2.0 * math.atan2(p['orientation']['z'], p['orientation']['w'])
                     for p in poses]])
    return position.reshape(1, -1, 2), np.clip(yaw.reshape(1, -1), -math.pi, math.pi)


def score_to_payload(score: float) -> Payload:
    """Return the /tracking/score payload (std_msgs/Float64)."""
    return {'data': float(score)}


def payload_to_score(payload: Payload) -> float:
    """Return the score a /tracking/score payload carries."""
    return float(payload['data'])


def _marker_payload(marker: ArenaMarker) -> Payload:
    x, y, z = marker.position_m
    return {
        'header': {'frame_id': ARENA_FRAME}, 'ns': marker.namespace, 'id': marker.marker_id,
        'type': int(marker.shape), 'action': _MARKER_ADD,
        'pose': {'position': {'x': x, 'y': y, 'z': z},
                 'orientation': {'z': math.sin(marker.yaw_rad / 2.0),
                                 'w': math.cos(marker.yaw_rad / 2.0)}},
        'scale': dict(zip('xyz', marker.scale_m, strict=True)),
        'color': dict(zip('rgba', marker.rgba, strict=True)),
        'frame_locked': True,
        'points': [{'x': px, 'y': py, 'z': pz} for px, py, pz in marker.points_m],
    }


def markers_to_payload(markers: Sequence[ArenaMarker]) -> Payload:
    """Return the /arena/markers payload (visualization_msgs/MarkerArray) drawing `markers`."""
    return {'markers': [_marker_payload(marker) for marker in markers]}


def _marker(item: Payload) -> ArenaMarker:
    where = f'/arena/markers: marker {item["ns"]}/{item["id"]}'
    if item['type'] not in {int(shape) for shape in MarkerShape}:
        raise MessageError(f'{where} has type {item["type"]}, '
                           f'not one of {[int(s) for s in MarkerShape]}')
    pose, scale, color = item['pose'], item['scale'], item['color']
    try:
        return ArenaMarker(
            namespace=item['ns'], marker_id=item['id'], shape=MarkerShape(item['type']),
            position_m=tuple(pose['position'][axis] for axis in 'xyz'),
            yaw_rad=2.0 * math.atan2(pose['orientation']['z'], pose['orientation']['w']),
            scale_m=tuple(scale[axis] for axis in 'xyz'),
            rgba=tuple(color[channel] for channel in 'rgba'),
            points_m=tuple((p['x'], p['y'], p['z']) for p in item['points']))
    except ReadingsError as error:
        raise MessageError(f'/arena/markers: {error}') from error


def payload_to_markers(payload: Payload) -> list[ArenaMarker]:
    """Return the arena markers of an /arena/markers payload.

    Raises:
        MessageError: on a marker shape outside `MarkerShape` or a value `ArenaMarker` rejects.
    """
    return [_marker(item) for item in payload['markers']]
