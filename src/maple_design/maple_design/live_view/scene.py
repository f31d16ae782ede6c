"""What the live view draws: the arena, the robots and the score as Foxglove scene messages.

Pure (no rclpy, no server): the arena comes as the `ArenaMarker` values the simulator and the
lab tracker publish on /arena/markers (so the live view draws the walls, floor and lights as
recordings do), the robots as the tracked poses of one control step, the score as a number.
Everything is in the arena frame; a step is stamped t x 0.1 s, as on /clock.

The topics take the contract's names (/arena/markers, /tracking/poses, /tracking/score), so
the layout shipped for recordings finds them; over the live view they carry Foxglove's own
types: `foxglove.SceneUpdate` for the first two, and for the score a JSON object whose
`data` field is the score, as `std_msgs/Float64` names it, with the step beside it.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

from foxglove.messages import (
    ArrowPrimitive,
    Color,
    CubePrimitive,
    CylinderPrimitive,
    KeyValuePair,
    LinePrimitive,
    LinePrimitiveLineType,
    Point3,
    Pose,
    Quaternion,
    SceneEntity,
    SceneUpdate,
    SpherePrimitive,
    TextPrimitive,
    Timestamp,
    TriangleListPrimitive,
    Vector3,
)
import numpy as np
from numpy.typing import NDArray

from maple_controller.contract.markers import ArenaMarker, MarkerShape
from maple_controller.contract.payloads import step_to_time_ns
from maple_controller.contract.topics import ARENA_FRAME, robot_namespace
from maple_controller.reference_model import CONTROL_PERIOD_S
from maple_sim.physics.epuck import EPUCK_RADIUS_M

ARENA_TOPIC = '/arena/markers'
ROBOTS_TOPIC = '/tracking/poses'
SCORE_TOPIC = '/tracking/score'

BODY_HEIGHT_M = 0.05
_BODY_RGBA = (0.2, 0.45, 0.85, 0.9)
_HEADING_RGBA = (1.0, 0.69, 0.0, 1.0)
_TEXT_RGBA = (1.0, 1.0, 1.0, 1.0)
SCORE_ENTITY = 'score'
SCORE_TEXT_HEIGHT_M = 0.3
"""The score's label floats this high above the arena's centre."""


def step_timestamp(step: int) -> Timestamp:
    """Return the simulated time of control step `step` (t x 0.1 s), as /clock carries it."""
    seconds, nanoseconds = divmod(step_to_time_ns(step), 10**9)
    return Timestamp(seconds, nanoseconds)


def _colour(rgba: Sequence[float]) -> Color:
    r, g, b, a = rgba
    return Color(r=r, g=g, b=b, a=a)


def _pose(x: float, y: float, z: float, yaw_rad: float) -> Pose:
    return Pose(position=Vector3(x=x, y=y, z=z),
                orientation=Quaternion(x=0.0, y=0.0, z=math.sin(yaw_rad / 2.0),
                                       w=math.cos(yaw_rad / 2.0)))


def _marker_primitive(marker: ArenaMarker) -> tuple[str, object]:
    """Return (the SceneEntity field, the primitive) drawing one arena marker."""
    pose = _pose(*marker.position_m, marker.yaw_rad)
    size = Vector3(x=marker.scale_m[0], y=marker.scale_m[1], z=marker.scale_m[2])
    colour = _colour(marker.rgba)
    if marker.shape == MarkerShape.CUBE:
        return 'cubes', CubePrimitive(pose=pose, size=size, color=colour)
    if marker.shape == MarkerShape.SPHERE:
        return 'spheres', SpherePrimitive(pose=pose, size=size, color=colour)
    if marker.shape == MarkerShape.CYLINDER:
        return 'cylinders', CylinderPrimitive(pose=pose, size=size, bottom_scale=1.0,
                                              top_scale=1.0, color=colour)
    points = [Point3(x=x, y=y, z=z) for x, y, z in marker.points_m]
    if marker.shape == MarkerShape.TRIANGLE_LIST:
        return 'triangles', TriangleListPrimitive(pose=pose, points=points, color=colour)
    return 'lines', LinePrimitive(type=LinePrimitiveLineType.LineStrip, pose=pose,
                                  thickness=marker.scale_m[0], points=points, color=colour)


def arena_scene(markers: Sequence[ArenaMarker]) -> SceneUpdate:
    """Return the arena as one scene entity per marker, ids '<namespace>/<id>', kept forever."""
    entities = []
    for marker in markers:
        field, primitive = _marker_primitive(marker)
        entities.append(SceneEntity(
            timestamp=step_timestamp(0), frame_id=ARENA_FRAME,
            id=f'{marker.namespace}/{marker.marker_id}', frame_locked=True,
            **{field: [primitive]}))
    return SceneUpdate(entities=entities)


def robot_entity(robot: int, x: float, y: float, yaw_rad: float, step: int) -> SceneEntity:
    """Return robot `robot` at (x, y) heading `yaw_rad`: a body and an arrow along its heading.

    The arrow's pose is the tracked pose itself (height 0), so a reader of the scene gets the
    pose back from it exactly; the body is a cylinder of the e-puck's size on the floor.
    """
    name = robot_namespace(robot)[1:]
    arrow = ArrowPrimitive(pose=_pose(x, y, 0.0, yaw_rad),
                           shaft_length=EPUCK_RADIUS_M, shaft_diameter=0.008,
                           head_length=0.02, head_diameter=0.02,
                           color=_colour(_HEADING_RGBA))
    body = CylinderPrimitive(
        pose=_pose(x, y, BODY_HEIGHT_M / 2.0, yaw_rad),
        size=Vector3(x=2 * EPUCK_RADIUS_M, y=2 * EPUCK_RADIUS_M, z=BODY_HEIGHT_M),
        bottom_scale=1.0, top_scale=1.0, color=_colour(_BODY_RGBA))
    return SceneEntity(timestamp=step_timestamp(step), frame_id=ARENA_FRAME, id=name,
                       arrows=[arrow], cylinders=[body],
                       metadata=[KeyValuePair(key='step', value=str(step))])


def score_label(score: float | None, step: int) -> str:
    """Return the text shown above the arena: the step, its time and the score so far."""
    shown = 'none yet' if score is None else f'{score:.4f}'
    return f'step {step} ({step * CONTROL_PERIOD_S:.1f} s)   score {shown}'


def robots_scene(position_m: NDArray[np.float64], yaw_rad: NDArray[np.float64], step: int,
                 score: float | None) -> SceneUpdate:
    """Return one step's robots (ids 'epuck_NN') and the score's label (id 'score').

    Args:
        position_m: (N, 2) every robot's centre in the arena frame, metres.
        yaw_rad: (N,) every robot's heading, radians.
        step: the control step the poses are of.
        score: the latest score heard, or None before the first.
    """
    entities = [robot_entity(robot, float(x), float(y), float(yaw), step)
                for robot, ((x, y), yaw) in enumerate(zip(position_m, yaw_rad, strict=True))]
    text = TextPrimitive(pose=_pose(0.0, 0.0, SCORE_TEXT_HEIGHT_M, 0.0), billboard=True,
                         font_size=14.0, scale_invariant=True, color=_colour(_TEXT_RGBA),
                         text=score_label(score, step))
    entities.append(SceneEntity(timestamp=step_timestamp(step), frame_id=ARENA_FRAME,
                                id=SCORE_ENTITY, texts=[text]))
    return SceneUpdate(entities=entities)


def score_schema() -> dict[str, Any]:
    """Return the JSON schema of the score channel (Foxglove plots `/tracking/score.data`)."""
    return {
        'type': 'object',
        'title': 'maple score',
        'properties': {
            'data': {'type': 'number', 'description': "the mission's score so far"},
            'step': {'type': 'integer', 'description': 'the last control step seen when it came'},
        },
    }


def score_message(score: float, step: int) -> dict[str, Any]:
    """Return the score channel's message: the score (`data`) and the last step seen."""
    return {'data': float(score), 'step': int(step)}
