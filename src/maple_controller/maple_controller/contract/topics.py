"""Every topic of the contract: its name, its message type and its QoS, as plain values.

The simulator, the controllers, the tracker, the recorder and replay all take their topics
from here (through `maple_controller.ros.topics` when they use rclpy), so the two sides of a
connection cannot disagree.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

ARENA_FRAME = 'arena'
"""The fixed frame of poses and markers; recordings carry /tf from it to every robot's frame."""


@dataclass(frozen=True)
class Qos:
    """A QoS profile as the contract states it (history is always keep-last).

    Attributes:
        depth: messages kept (at least 1).
        reliable: reliable delivery (else best effort).
        transient_local: the last `depth` messages stay available to late subscribers.
    """

    depth: int
    reliable: bool = True
    transient_local: bool = False

    def with_depth_at_least(self, depth: int) -> Qos:
        """Return this profile keeping at least the last `depth` messages (still compatible).

        History is not part of QoS compatibility, so a reader that is not waited for (the
        tracker, a recorder) can keep more than the writer does, and lose nothing when it falls
        behind.
        """
        return replace(self, depth=max(self.depth, depth))

    def for_whole_episode(self, duration_steps: int) -> Qos:
        """Return this profile keeping every message of an episode (one before the first step).

        For the ends of a per-step topic that nobody waits for (the tracker's poses and
        scores): a writer must keep them too, since a reader on this host may read a small
        message from the writer's own memory (Fast DDS data sharing), where the writer's
        history reuses its slots.
        """
        return self.with_depth_at_least(duration_steps + 1)


STREAM_QOS = Qos(depth=10)
"""Per-step data: reliable, so a lockstep episode never loses a step."""

LATCHED_QOS = Qos(depth=1, transient_local=True)
"""The last value stays available to late subscribers (arena markers)."""

SCORE_QOS = Qos(depth=100, transient_local=True)
"""A per-step value whose last one is final (the score): a subscriber of depth 1 joining late
gets the latest one, so the final score stays latched, and the publisher keeps the last 100
for resending to a reader that fell behind (with a depth of 1, a score that needed resending
could be replaced before it was)."""

PROGRESS_QOS = Qos(depth=10, transient_local=True)
"""Reliable and kept for late readers: DDS matches a connection's two ends separately, so the
simulator may see a recorder's writer before that writer sees the simulator; a volatile
report sent in between (step 0's, on a loaded machine) would be lost and stall the episode."""


@dataclass(frozen=True)
class Topic:
    """One topic of the contract.

    Attributes:
        name: absolute name ('/tracking/poses'), or relative to a robot namespace ('proximity').
        type_name: the message type as ROS 2 names it ('sensor_msgs/msg/PointCloud2').
        qos: the QoS profile both sides use.
    """

    name: str
    type_name: str
    qos: Qos

    def in_namespace(self, namespace: str) -> str:
        """Return the absolute name of a per-robot topic in `namespace` ('/epuck_03')."""
        if self.name.startswith('/'):
            raise ValueError(f'{self.name} is not a per-robot topic')
        return f'{namespace}/{self.name}'


POINT_CLOUD = 'sensor_msgs/msg/PointCloud2'
PROXIMITY = Topic('proximity', POINT_CLOUD, STREAM_QOS)
LIGHT = Topic('light', POINT_CLOUD, STREAM_QOS)
GROUND = Topic('ground', POINT_CLOUD, STREAM_QOS)
RANGE_AND_BEARING = Topic('range_and_bearing', POINT_CLOUD, STREAM_QOS)
CMD_VEL = Topic('cmd_vel', 'geometry_msgs/msg/TwistStamped', STREAM_QOS)
CLOCK = Topic('/clock', 'rosgraph_msgs/msg/Clock', STREAM_QOS)
TRACKING_POSES = Topic('/tracking/poses', 'geometry_msgs/msg/PoseArray', STREAM_QOS)
TRACKING_SCORE = Topic('/tracking/score', 'std_msgs/msg/Float64', SCORE_QOS)
ARENA_MARKERS = Topic('/arena/markers', 'visualization_msgs/msg/MarkerArray', LATCHED_QOS)

RECORDER_PROGRESS = Topic('/recorder/progress', 'rosgraph_msgs/msg/Clock', PROGRESS_QOS)
"""The simulator's side channel of a lockstep episode, not recorded: a recorder publishes the
stamp of every step whose /tracking/poses it has recorded, and a lockstep simulator awaiting
recorders advances past step t only once each of them has reported t, so a recorder slower
than the robots slows the episode down instead of losing messages."""

TF_QOS = Qos(depth=100)
"""tf2's broadcaster QoS (`tf2_ros.DynamicBroadcasterQoS`): reliable, volatile, depth 100."""

TF = Topic('/tf', 'tf2_msgs/msg/TFMessage', TF_QOS)
"""Recorded, not live: arena -> `epuck_NN/base_link` of every robot from the tracked poses, at
every step, so that a 3D view places each robot's point clouds. No PyPI wheel ships
tf2_msgs, so no node publishes it; the recorders derive it from /tracking/poses."""

ROBOT_SENSOR_TOPICS = (PROXIMITY, LIGHT, GROUND, RANGE_AND_BEARING)
"""What a robot senses, in the order of `payloads.RobotSensorPayloads`."""

ROBOT_TOPICS = (*ROBOT_SENSOR_TOPICS, CMD_VEL)
GLOBAL_TOPICS = (CLOCK, TRACKING_POSES, TRACKING_SCORE, ARENA_MARKERS)
"""The world's live topics."""
RECORDED_ONLY_TOPICS = (TF,)
"""Topics recordings carry beyond the live ones."""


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


def recorded_topics(num_robots: int) -> list[tuple[str, Topic]]:
    """Return (absolute name, topic) of every recorded topic: the live ones, then /tf."""
    return all_topics(num_robots) + [(topic.name, topic) for topic in RECORDED_ONLY_TOPICS]


def all_topic_names(num_robots: int) -> list[str]:
    """Return every absolute topic name of a swarm of `num_robots`, robots first."""
    return [name for name, _ in all_topics(num_robots)]
