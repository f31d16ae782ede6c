"""Publishes every live topic of the contract and prints what rosbag2 would record of each.

rosbag2 records a topic's `offered_qos_profiles` and `topic_type_hash` from the publishers
discovery reports (`get_publishers_info_by_topic`); this prints them as rosbag2 (Jazzy)
serialises them, one JSON object {topic: [offered_qos_profiles, topic_type_hash]}.

    python rosbag2_offers_driver.py
"""

from __future__ import annotations

import json
import sys
import time

import rclpy
from rclpy.node import Node

from maple_controller.ros import topics

_SECONDS = 10**9


def _duration(duration) -> str:
    seconds, nanoseconds = divmod(duration.nanoseconds, _SECONDS)
    return f'\n    sec: {seconds}\n    nsec: {nanoseconds}'


def rosbag2_qos_text(qos) -> str:
    """An endpoint's QoS as rosbag2's `serialize_rclcpp_qos_vector` writes it (version 9)."""
    return (f'- history: {qos.history.name.lower()}\n'
            f'  depth: {qos.depth}\n'
            f'  reliability: {qos.reliability.name.lower()}\n'
            f'  durability: {qos.durability.name.lower()}\n'
            f'  deadline:{_duration(qos.deadline)}\n'
            f'  lifespan:{_duration(qos.lifespan)}\n'
            f'  liveliness: {qos.liveliness.name.lower()}\n'
            f'  liveliness_lease_duration:{_duration(qos.liveliness_lease_duration)}\n'
            '  avoid_ros_namespace_conventions: '
            f'{str(qos.avoid_ros_namespace_conventions).lower()}')


def main() -> int:
    rclpy.init()
    node = Node('rosbag2_offers')
    live = topics.all_topics(1)
    keep = [node.create_publisher(topic.msg_type, name, topic.qos) for name, topic in live]
    offers: dict[str, list[str]] = {}
    deadline = time.monotonic() + 10.0
    while len(offers) < len(live) and time.monotonic() < deadline:
        for name, _ in live:
            for info in node.get_publishers_info_by_topic(name):
                offers[name] = [rosbag2_qos_text(info.qos_profile), str(info.topic_type_hash)]
        time.sleep(0.05)
    print(json.dumps(offers))
    del keep
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
