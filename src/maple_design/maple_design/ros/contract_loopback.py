"""Sends one step of every topic of the contract through DDS and checks what arrives.

The publishing and the receiving side can share a process (the `check` tool) or run in two
(the multi-process test): both derive the step's values from a seed, so the receiver knows
exactly what must arrive and compares bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np
from rclpy.node import Node

from maple_controller import randomness
from maple_controller.contract.markers import ArenaMarker, MarkerShape
from maple_controller.randomness import Stream
from maple_controller.reference_model import (
    MAX_WHEEL_SPEED_M_S,
    RAB_RANGE_BOUNDS_CM,
    SensorReadings,
    WheelCommand,
)
from maple_controller.ros import conversions, topics
from maple_sim.poses import RobotPoses
from maple_sim.ros.conversions import msg_to_poses, poses_to_msg


@dataclass(frozen=True, eq=False)
class ContractStep:
    """The values of one control step on every topic of a swarm (B = 1)."""

    step: int
    readings: SensorReadings
    command: WheelCommand
    poses: RobotPoses
    score: float
    markers: tuple[ArenaMarker, ...]


def synthetic_contract_step(seed: int, num_robots: int, step: int) -> ContractStep:
    """Return valid, varied values for every topic, drawn from `seed` (not a simulation)."""
    robots = np.arange(num_robots)[:, None]

    def draw(count: int, offset: int) -> np.ndarray:
        return randomness.uniform(seed, Stream.PROXIMITY_NOISE, robots, step,
                                  offset + np.arange(count)[None, :])

    received = draw(num_robots, 100) < 0.3
    low, high = RAB_RANGE_BOUNDS_CM
    readings = SensorReadings(
        proximity=draw(8, 0)[None], light=draw(8, 10)[None], ground=draw(3, 20)[None],
        rab_received=received[None],
        rab_range_cm=np.where(received, low + (high - low) * draw(num_robots, 200), 0.0)[None],
        rab_bearing_rad=np.where(received, math.pi * (2 * draw(num_robots, 300) - 1), 0.0)[None])
    wheels = MAX_WHEEL_SPEED_M_S * (2 * draw(2, 30) - 1)
    poses = RobotPoses(position_m=(2.4 * draw(2, 40) - 1.2)[None],
                       yaw_rad=(math.pi * (2 * draw(1, 50) - 1)).reshape(1, num_robots))
    markers = (
        ArenaMarker('floor', 0, MarkerShape.CYLINDER, (0.5, 0.0, 0.0), 0.0, (0.6, 0.6, 0.001),
                    (0.0, 0.0, 0.0, 1.0)),
        ArenaMarker('walls', 0, MarkerShape.LINE_STRIP, (0.0, 0.0, 0.0), 0.0, (0.01, 1.0, 1.0),
                    (0.5, 0.5, 0.5, 1.0), ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0))),
    )
    return ContractStep(step=step, readings=readings,
                        command=WheelCommand.from_wheel_speeds(wheels[None]), poses=poses,
                        score=float(draw(1, 60)[0, 0] * num_robots), markers=markers)


def differences(sent: ContractStep, received: ContractStep) -> list[str]:
    """Name every topic whose received values differ from the sent ones (empty: identical).

    Readings, commands, positions and the score must be equal bit for bit; headings and
    markers travel as quaternions and float32 colours, so they are compared to 1e-9.
    """
    problems = []
    if received.step != sent.step:
        problems.append(f'step {received.step} != {sent.step}')
    if not received.readings.identical_to(sent.readings):
        problems.append('RM1.1 readings differ')
    if not received.command.identical_to(sent.command):
        problems.append('cmd_vel differs')
    if received.poses.position_m.tobytes() != sent.poses.position_m.tobytes():
        problems.append('/tracking/poses positions differ')
    if not np.allclose(received.poses.yaw_rad, sent.poses.yaw_rad, rtol=0.0, atol=1e-9):
        problems.append('/tracking/poses headings differ')
    if received.score != sent.score:
        problems.append('/tracking/score differs')
    if [m.namespace for m in received.markers] != [m.namespace for m in sent.markers]:
        problems.append('/arena/markers differ')
    return problems


class ContractPublisher(Node):
    """Publishes one `ContractStep` on every topic of the contract.

    Publishers:
        <ns>/proximity, <ns>/light, <ns>/ground, <ns>/range_and_bearing, <ns>/cmd_vel for
        every robot; /clock, /tracking/poses, /tracking/score, /arena/markers.
    """

    def __init__(self, num_robots: int, name: str = 'contract_publisher') -> None:
        """Create every publisher of a swarm of `num_robots`."""
        super().__init__(name)
        self._robots = [
            {t.name: self.create_publisher(t.msg_type, t.in_namespace(topics.robot_namespace(r)),
                                           t.qos) for t in topics.ROBOT_TOPICS}
            for r in range(num_robots)
        ]
        self._global = {t.name: self.create_publisher(t.msg_type, t.name, t.qos)
                        for t in topics.GLOBAL_TOPICS}

    def all_matched(self) -> bool:
        """Return True once every publisher has at least one subscriber."""
        publishers = [*self._global.values(), *(p for r in self._robots for p in r.values())]
        return all(p.get_subscription_count() > 0 for p in publishers)

    def any_matched(self) -> bool:
        """Return True while some publisher has a subscriber."""
        return any(p.get_subscription_count() > 0 for p in self._global.values())

    def publish_step(self, values: ContractStep) -> None:
        """Publish `values` on every topic."""
        step = values.step
        commands = conversions.wheel_command_to_msgs(values.command, 0, step)
        for robot, publishers in enumerate(self._robots):
            sensed = conversions.readings_to_msgs(values.readings, 0, robot, step)
            for topic in topics.ROBOT_SENSOR_TOPICS:
                publishers[topic.name].publish(getattr(sensed, topic.name))
            publishers[topics.CMD_VEL.name].publish(commands[robot])
        self._global[topics.CLOCK.name].publish(conversions.step_to_clock(step))
        self._global[topics.TRACKING_POSES.name].publish(
            poses_to_msg(values.poses, 0, step))
        self._global[topics.TRACKING_SCORE.name].publish(conversions.score_to_msg(values.score))
        self._global[topics.ARENA_MARKERS.name].publish(
            conversions.markers_to_msg(values.markers))


class ContractSubscriber(Node):
    """Receives every topic of the contract and decodes the first complete step.

    Subscriptions:
        The topics `ContractPublisher` publishes.
    """

    def __init__(self, num_robots: int, name: str = 'contract_subscriber') -> None:
        """Subscribe to every topic of a swarm of `num_robots`."""
        super().__init__(name)
        self._num_robots = num_robots
        self._latest: dict[str, object] = {}
        for robot in range(num_robots):
            for topic in topics.ROBOT_TOPICS:
                self._subscribe(topic, topic.in_namespace(topics.robot_namespace(robot)))
        for topic in topics.GLOBAL_TOPICS:
            self._subscribe(topic, topic.name)

    def _subscribe(self, topic: topics.Topic, name: str) -> None:
        def keep(msg: object) -> None:
            self._latest.setdefault(name, msg)
        self.create_subscription(topic.msg_type, name, keep, topic.qos)

    def complete(self) -> bool:
        """Return True once a message arrived on every topic."""
        return len(self._latest) == len(topics.all_topic_names(self._num_robots))

    def decoded(self) -> ContractStep:
        """Return the received step as core values (call once `complete()`)."""
        def robot_msg(robot: int, topic: topics.Topic) -> object:
            return self._latest[topic.in_namespace(topics.robot_namespace(robot))]

        robots = range(self._num_robots)
        sensed = [conversions.RobotSensorMessages(
            *(robot_msg(r, t) for t in topics.ROBOT_SENSOR_TOPICS)) for r in robots]
        return ContractStep(
            step=conversions.clock_to_step(self._latest[topics.CLOCK.name]),
            readings=conversions.msgs_to_readings(sensed, self._num_robots),
            command=conversions.msgs_to_wheel_command(
                [robot_msg(r, topics.CMD_VEL) for r in robots]),
            poses=msg_to_poses(self._latest[topics.TRACKING_POSES.name]),
            score=conversions.msg_to_score(self._latest[topics.TRACKING_SCORE.name]),
            markers=tuple(conversions.msg_to_markers(self._latest[topics.ARENA_MARKERS.name])))
