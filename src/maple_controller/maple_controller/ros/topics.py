"""The RM1.1 topic contract (DESIGN.md): every topic's name, message type and QoS, in one place.

The simulator, the controllers, the tracker, the recorder and replay all take their topics
from here, so the two sides of a connection cannot disagree.
"""

from __future__ import annotations

from dataclasses import dataclass

from geometry_msgs.msg import PoseArray, TwistStamped
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
)
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import Float64
from visualization_msgs.msg import MarkerArray

ARENA_FRAME = 'arena'
"""The fixed frame of poses and markers (no TF is needed)."""

STREAM_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE)
"""Per-step data: reliable, so a lockstep episode never loses a step."""

LATCHED_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""The last value stays available to late subscribers (arena markers)."""

SCORE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""A per-step value whose last one is final (the score): a subscriber of depth 1 joining late
gets the latest one, so the final score stays latched, and the publisher keeps the last 100
for resending to a reader that fell behind (with a depth of 1, a score that needed resending
could be replaced before it was)."""


def with_depth_at_least(qos: QoSProfile, depth: int) -> QoSProfile:
    """Return `qos` keeping at least the last `depth` messages (still compatible with `qos`).

    History is not part of QoS compatibility, so a reader that is not waited for (the tracker,
    a recorder) can keep more than the writer does, and lose nothing when it falls behind.
    """
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=max(qos.depth, depth),
                      reliability=qos.reliability, durability=qos.durability)


def for_whole_episode(qos: QoSProfile, duration_steps: int) -> QoSProfile:
    """Return `qos` keeping every message of an episode (one before the first step, one per step).

    For the ends of a per-step topic that nobody waits for (the tracker's poses and scores):
    a writer must keep them too, since a reader on this host may read a small message from the
    writer's own memory (Fast DDS data sharing), where the writer's history reuses its slots.
    """
    return with_depth_at_least(qos, duration_steps + 1)


@dataclass(frozen=True)
class Topic:
    """One topic of the contract.

    Attributes:
        name: absolute name ('/tracking/poses'), or relative to a robot namespace ('proximity').
        msg_type: the message class.
        qos: the QoS profile both sides use.
    """

    name: str
    msg_type: type
    qos: QoSProfile

    def in_namespace(self, namespace: str) -> str:
        """Return the absolute name of a per-robot topic in `namespace` ('/epuck_03')."""
        if self.name.startswith('/'):
            raise ValueError(f'{self.name} is not a per-robot topic')
        return f'{namespace}/{self.name}'


PROXIMITY = Topic('proximity', PointCloud2, STREAM_QOS)
LIGHT = Topic('light', PointCloud2, STREAM_QOS)
GROUND = Topic('ground', PointCloud2, STREAM_QOS)
RANGE_AND_BEARING = Topic('range_and_bearing', PointCloud2, STREAM_QOS)
CMD_VEL = Topic('cmd_vel', TwistStamped, STREAM_QOS)
CLOCK = Topic('/clock', Clock, STREAM_QOS)
TRACKING_POSES = Topic('/tracking/poses', PoseArray, STREAM_QOS)
TRACKING_SCORE = Topic('/tracking/score', Float64, SCORE_QOS)
ARENA_MARKERS = Topic('/arena/markers', MarkerArray, LATCHED_QOS)

ROBOT_SENSOR_TOPICS = (PROXIMITY, LIGHT, GROUND, RANGE_AND_BEARING)
"""What a robot senses, in the order of `conversions.RobotSensorMessages`."""

ROBOT_TOPICS = (*ROBOT_SENSOR_TOPICS, CMD_VEL)
GLOBAL_TOPICS = (CLOCK, TRACKING_POSES, TRACKING_SCORE, ARENA_MARKERS)


def robot_namespace(robot: int) -> str:
    """Return the namespace of robot `robot` ('/epuck_00' ... '/epuck_19')."""
    if robot < 0:
        raise ValueError(f'robot index must be non-negative, got {robot}')
    return f'/epuck_{robot:02d}'


def robot_frame(robot: int) -> str:
    """Return the frame id of robot `robot`'s body ('epuck_00/base_link')."""
    return f'{robot_namespace(robot)[1:]}/base_link'


def all_topics(num_robots: int) -> list[tuple[str, Topic]]:
    """Return (absolute name, topic) of every topic of a swarm of `num_robots`, robots first."""
    named = [
        (topic.in_namespace(robot_namespace(robot)), topic)
        for robot in range(num_robots) for topic in ROBOT_TOPICS
    ]
    return named + [(topic.name, topic) for topic in GLOBAL_TOPICS]


def all_topic_names(num_robots: int) -> list[str]:
    """Return every absolute topic name of a swarm of `num_robots`, robots first."""
    return [name for name, _ in all_topics(num_robots)]
