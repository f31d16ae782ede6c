"""`ros2 run maple_controller controller`: e-pucks' control software as ROS 2 nodes.

One `ControllerNode` per robot, in the robot's namespace: it gathers the four RM1.1 readings
of a control step and answers with the wheel command stamped as the readings were. One
process may host several robots on one executor (`count`), which is how a graph episode runs
its swarm by default; the robots it hosts share one `HostedControl`, which runs the control
software once per step over all of them (the batch path's vectorised controller, with B = 1
and N = count, and the robots' own ids), so a step costs one controller call, not `count`.
"""

from __future__ import annotations

import sys
from typing import Callable, Sequence

import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from maple_controller.execution.controller import make_controller
from maple_controller.modules.catalogue import CatalogueError
from maple_controller.ros import conversions, topics
from maple_controller.ros.endpoints import quiet_publisher_events, quiet_subscription_events
from maple_controller.ros.matching import once_heard
from maple_controller.ros.shutdown import shut_down, stopped_by_signals
from maple_controller.software import ControlSoftware
from maple_controller.software.parameters import SoftwareError
from maple_controller.software.source import load_software

Answer = Callable[[int, object], None]
"""Publishes one robot's cmd_vel message: (robot, message)."""


class HostedControl:
    """The control software of the consecutive robots one process hosts, stepped together.

    A step runs once every hosted robot's readings of it are complete; steps are answered in
    order, and a step left incomplete when a later one completes is dropped.
    """

    def __init__(self, first: int, count: int, num_robots: int, software: ControlSoftware,
                 profile: str = 'automode', seed: int = 0) -> None:
        """Drive robots `first` .. `first + count - 1` of a swarm of `num_robots`."""
        self.first, self.count, self.num_robots = first, count, num_robots
        self.controller = make_controller([software], profile, num_robots=count)
        self.controller.reset([seed], robot_ids=np.arange(first, first + count)[None])
        self._pending: dict[int, dict[int, conversions.RobotSensorMessages]] = {}
        self.answers: dict[int, Answer] = {}
        self.last_step = -1

    def offer(self, robot: int, step: int, sensed: conversions.RobotSensorMessages) -> None:
        """Take one robot's complete readings of `step`; answer the step once all are in."""
        if step <= self.last_step:
            return
        readings = self._pending.setdefault(step, {})
        readings[robot] = sensed
        if len(readings) == self.count:
            self._answer(step, self._pending.pop(step))
            for stale in [s for s in self._pending if s < step]:
                del self._pending[stale]

    def _answer(self, step: int, sensed: dict[int, conversions.RobotSensorMessages]) -> None:
        robots = range(self.first, self.first + self.count)
        readings = conversions.msgs_to_readings([sensed[r] for r in robots], self.num_robots)
        command = self.controller.step(readings, step)
        self.last_step = step
        for robot, msg in zip(robots, conversions.wheel_command_to_msgs(
                command, 0, step, self.first), strict=True):
            self.answers[robot](robot, msg)


class ControllerNode(Node):
    """The RM1.1 endpoints of one robot, answered by the control of the robots it shares with.

    Subscriptions (made once <ns>/cmd_vel has `listeners` subscribers, see `matching`):
        <ns>/proximity, <ns>/light, <ns>/ground, <ns>/range_and_bearing
        (sensor_msgs/PointCloud2), all stamped with the control step.

    Publishers:
        <ns>/cmd_vel (geometry_msgs/TwistStamped): the answer to each complete step.
    """

    def __init__(self, robot: int, control: HostedControl, listeners: int = 0) -> None:
        """Serve robot `robot`, one of the robots `control` drives, once `listeners` listen."""
        super().__init__('controller', namespace=topics.robot_namespace(robot),
                         start_parameter_services=False)  # its parameters are the host's
        self.robot, self.control = robot, control
        self._pending: dict[int, dict[str, object]] = {}
        self._publisher = self.create_publisher(
            topics.CMD_VEL.msg_type, topics.CMD_VEL.name, topics.CMD_VEL.qos,
            event_callbacks=quiet_publisher_events())
        control.answers[robot] = lambda _, msg: self._publisher.publish(msg)
        once_heard(self, self._publisher, listeners, self._listen)

    def _listen(self) -> None:
        for topic in topics.ROBOT_SENSOR_TOPICS:
            self.create_subscription(topic.msg_type, topic.name, self._keeper(topic.name),
                                     topic.qos, event_callbacks=quiet_subscription_events())

    def _keeper(self, name: str) -> Callable[[object], None]:
        def keep(msg: object) -> None:
            try:
                step = conversions.stamp_to_step(msg.header.stamp, name)
                readings = self._pending.setdefault(step, {})
                readings[name] = msg
                if len(readings) == len(topics.ROBOT_SENSOR_TOPICS):
                    sensed = conversions.RobotSensorMessages(**self._pending.pop(step))
                    self._drop_before(step)
                    self.control.offer(self.robot, step, sensed)
            except ValueError as error:  # a message breaking the contract: say so, go on
                self.get_logger().error(f'{name}: {error}')
        return keep

    def _drop_before(self, step: int) -> None:
        for stale in [s for s in self._pending if s < step]:
            del self._pending[stale]


def host_nodes(host: Node) -> list[ControllerNode]:
    """Create the controller nodes the host's parameters ask for.

    Parameters (of the host, i.e. of the process):
        robot (int): the first robot to drive (default 0).
        count (int): how many consecutive robots this process drives (default 1).
        robots (int): the swarm size (default 20).
        software (string): an AutoMoDe string, or a file holding one or YAML.
        profile (string): the module profile (default 'automode').
        seed (int): the episode seed (default 0).
        listeners (int): subscribe to the readings only once each robot's cmd_vel has this
            many subscribers (default 0; a graph episode passes the simulator and recorders).
    """
    value = {name: host.declare_parameter(name, default).value for name, default in (
        ('robot', 0), ('count', 1), ('robots', 20), ('software', ''),
        ('profile', 'automode'), ('seed', 0), ('listeners', 0))}
    first, count, robots = value['robot'], value['count'], value['robots']
    if not (0 <= first and 1 <= count and first + count <= robots):
        raise SoftwareError(f'robots {first}..{first + count - 1} are not in a swarm of {robots}')
    if not value['software']:
        raise SoftwareError('parameter software (an AutoMoDe string or a file) is required')
    if value['listeners'] < 0:
        raise ValueError(f'parameter listeners must be >= 0, got {value["listeners"]}')
    control = HostedControl(first, count, robots, load_software(value['software']),
                            value['profile'], value['seed'])
    return [ControllerNode(robot, control, value['listeners'])
            for robot in range(first, first + count)]


def spin_nodes(nodes: Sequence[Node]) -> None:
    """Spin `nodes` on one executor until shut down (Ctrl-C, SIGTERM)."""
    executor = SingleThreadedExecutor()
    for node in nodes:
        executor.add_node(node)
    with stopped_by_signals():
        executor.spin()


def main(args: list[str] | None = None) -> int:
    """Host the controllers until shut down; a bad parameter is one line and exit status 2."""
    rclpy.init(args=args)
    host = rclpy.create_node('controller_host')
    try:
        nodes = host_nodes(host)
    except (SoftwareError, CatalogueError, ValueError) as error:
        print(f'controller: {error}', file=sys.stderr)
        shut_down()
        return 2
    # The host only reads the process's parameters: gone, it leaves the process's nodes named
    # after the robots it hosts (/epuck_NN/controller), distinct from any other process's.
    host.destroy_node()
    try:
        spin_nodes(nodes)
    finally:
        shut_down()
    return 0


if __name__ == '__main__':
    sys.exit(main())
