"""The topic contract (`maple_controller.contract.topics`) bound to rclpy: classes and profiles.

Every fact (name, type, QoS) is the contract's; this module only turns a type name into its
generated message class and a `Qos` into a `QoSProfile`, so nodes can write
`create_publisher(topic.msg_type, topic.name, topic.qos)`.
"""

from __future__ import annotations

from dataclasses import dataclass
import functools
import importlib

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from maple_controller.contract import topics as contract
from maple_controller.contract.topics import (  # noqa: F401 - the contract, re-exported
    ARENA_FRAME,
    robot_frame,
    robot_namespace,
)


def qos_profile(qos: contract.Qos) -> QoSProfile:
    """Return the rclpy profile of a contract QoS (keep last `qos.depth`)."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=qos.depth,
        reliability=ReliabilityPolicy.RELIABLE if qos.reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if qos.transient_local
                    else DurabilityPolicy.VOLATILE))


@functools.lru_cache(maxsize=None)
def message_class(type_name: str) -> type:
    """Return the generated class of 'pkg/msg/Type' (or 'pkg/Type').

    Raises:
        ImportError: when the package is not installed.
        AttributeError: when it has no such message.
    """
    package, _, name = type_name.rpartition('/')
    package = package.removesuffix('/msg')
    if not package:
        raise ImportError(f"'{type_name}' names no package ('pkg/msg/Type')")
    return getattr(importlib.import_module(f'{package}.msg'), name)


@dataclass(frozen=True)
class Topic:
    """A topic of the contract with its rclpy message class and QoS profile.

    Attributes:
        spec: the contract's topic.
        msg_type: the generated message class of `spec.type_name`.
        qos: the rclpy profile of `spec.qos`.
    """

    spec: contract.Topic
    msg_type: type
    qos: QoSProfile

    @property
    def name(self) -> str:
        """The contract's name (absolute, or relative to a robot namespace)."""
        return self.spec.name

    def in_namespace(self, namespace: str) -> str:
        """Return the absolute name of a per-robot topic in `namespace` ('/epuck_03')."""
        return self.spec.in_namespace(namespace)

    def qos_with_depth_at_least(self, depth: int) -> QoSProfile:
        """Return the profile keeping at least `depth` messages (`Qos.with_depth_at_least`)."""
        return qos_profile(self.spec.qos.with_depth_at_least(depth))

    def qos_for_whole_episode(self, duration_steps: int) -> QoSProfile:
        """Return the profile keeping a whole episode's messages (`Qos.for_whole_episode`)."""
        return qos_profile(self.spec.qos.for_whole_episode(duration_steps))


def bind(spec: contract.Topic) -> Topic:
    """Return `spec` with its message class and QoS profile."""
    return Topic(spec, message_class(spec.type_name), qos_profile(spec.qos))


PROXIMITY = bind(contract.PROXIMITY)
LIGHT = bind(contract.LIGHT)
GROUND = bind(contract.GROUND)
RANGE_AND_BEARING = bind(contract.RANGE_AND_BEARING)
CMD_VEL = bind(contract.CMD_VEL)
CLOCK = bind(contract.CLOCK)
TRACKING_POSES = bind(contract.TRACKING_POSES)
TRACKING_SCORE = bind(contract.TRACKING_SCORE)
ARENA_MARKERS = bind(contract.ARENA_MARKERS)
RECORDER_PROGRESS = bind(contract.RECORDER_PROGRESS)

ROBOT_SENSOR_TOPICS = tuple(bind(spec) for spec in contract.ROBOT_SENSOR_TOPICS)
ROBOT_TOPICS = tuple(bind(spec) for spec in contract.ROBOT_TOPICS)
GLOBAL_TOPICS = tuple(bind(spec) for spec in contract.GLOBAL_TOPICS)


def all_topics(num_robots: int) -> list[tuple[str, Topic]]:
    """Return (absolute name, topic) of every topic of a swarm of `num_robots`, robots first."""
    return [(name, bind(spec)) for name, spec in contract.all_topics(num_robots)]


def all_topic_names(num_robots: int) -> list[str]:
    """Return every absolute topic name of a swarm of `num_robots`, robots first."""
    return contract.all_topic_names(num_robots)
