"""Checks in one process that a controller and a tracker given `listeners` wait to be heard.

    python matching_driver.py

Prints one JSON object: for each node, whether it listened before its publisher had a
subscriber, and whether it listened once one came. Exit status 0 unless something broke.
"""

from __future__ import annotations

import json
import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from maple_controller.ros import topics
from maple_controller.ros.controller_node import ControllerNode, HostedControl
from maple_controller.software.automode_string import parse_software
from maple_tracking.ros.tracking_node import TrackingNode

SOFTWARE = '--fsm-config --nstates 1 --s0 0 --rwm0 5'


def listening(node: Node, names: set[str]) -> bool:
    """Return True once `node` subscribes to every topic of `names`."""
    return names <= {subscription.topic_name for subscription in node.subscriptions}


def spin_for(executor: SingleThreadedExecutor, seconds: float) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)


def main() -> int:
    rclpy.init(args=['--ros-args', '-p', 'listeners:=1', '-p', 'mission:=aggregation'])
    control = HostedControl(0, 1, 1, parse_software(SOFTWARE))
    controller = ControllerNode(0, control, listeners=1)
    tracker = TrackingNode()
    peer = rclpy.create_node('peer', use_global_arguments=False)
    executor = SingleThreadedExecutor()
    for node in (controller, tracker, peer):
        executor.add_node(node)
    readings = {topic.in_namespace('/epuck_00') for topic in topics.ROBOT_SENSOR_TOPICS}
    poses = {topics.TRACKING_POSES.name}
    spin_for(executor, 1.0)
    result = {'controller_before': listening(controller, readings),
              'tracker_before': listening(tracker, poses)}
    peer.create_subscription(topics.CMD_VEL.msg_type, '/epuck_00/cmd_vel', lambda _: None,
                             topics.CMD_VEL.qos)
    peer.create_subscription(topics.TRACKING_SCORE.msg_type, topics.TRACKING_SCORE.name,
                             lambda _: None, topics.TRACKING_SCORE.qos)
    deadline = time.monotonic() + 20.0
    while time.monotonic() < deadline and not (listening(controller, readings)
                                               and listening(tracker, poses)):
        executor.spin_once(timeout_sec=0.05)
    result.update(controller_after=listening(controller, readings),
                  tracker_after=listening(tracker, poses))
    print(json.dumps(result))
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
