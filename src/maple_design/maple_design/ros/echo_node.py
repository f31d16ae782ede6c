"""`ros2 run maple_design echo TOPIC [TYPE]`: print a live topic's messages as `ros2 topic echo`.

The PyPI wheels ship no ros2cli, so no `ros2 topic echo`: this prints each message as YAML
followed by a line '---', as ros2topic does (`cli.echo_text`). A topic of the contract is
read with the contract's type and QoS; another topic with TYPE, or with the type and QoS its
publishers offer once one is discovered (reliable and transient local only if all offer it).
/tf is recorded, not live (no wheel ships tf2_msgs), and is named as such.
"""

from __future__ import annotations

import argparse
import sys
import time

import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from maple_controller.contract import topics as contract
from maple_controller.ros import topics
from maple_controller.ros.shutdown import shut_down, stopped_by_signals
from maple_design.cli.echo_text import DEFAULT_TRUNCATE_LENGTH, echo_text, EchoOptions

DISCOVERY_POLL_S = 0.1
MAX_ROBOTS = 100


class EchoError(ValueError):
    """A topic that cannot be echoed. Names the topic and why."""


def contract_topic(name: str) -> contract.Topic | None:
    """Return the contract's topic named `name` (per-robot ones in any namespace), if any."""
    return dict(contract.recorded_topics(MAX_ROBOTS)).get(name)


def offered_qos(node: Node, name: str) -> QoSProfile:
    """Return the QoS that matches every publisher of `name` (as ros2topic chooses it)."""
    offers = [info.qos_profile for info in node.get_publishers_info_by_topic(name)]
    reliable = bool(offers) and all(
        q.reliability == ReliabilityPolicy.RELIABLE for q in offers)
    latched = bool(offers) and all(
        q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offers)
    return QoSProfile(
        depth=10,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def discovered_type(node: Node, name: str, wait_s: float) -> str:
    """Return the type publishers of `name` offer, waiting up to `wait_s` for one."""
    deadline = time.monotonic() + wait_s
    while True:
        for topic_name, types in node.get_topic_names_and_types():
            if topic_name == name and types:
                return types[0]
        if time.monotonic() >= deadline:
            raise EchoError(f'{name}: no publisher within {wait_s:g} s, and no type given')
        time.sleep(DISCOVERY_POLL_S)


def refuse_recorded_only(name: str) -> None:
    """Raise EchoError naming `name` if it is a topic recordings carry but no node publishes."""
    for topic in contract.RECORDED_ONLY_TOPICS:
        if topic.name == name:
            raise EchoError(f'{name} is recorded, not live ({topic.type_name} has no PyPI '
                            'wheel): open a recording in Foxglove (docs/foxglove.md)')


def subscription_of(node: Node, name: str, type_name: str | None,
                    wait_s: float) -> tuple[type, QoSProfile]:
    """Return the message class and QoS to read `name` with.

    Raises:
        EchoError: for a type that is not installed, or no type given or discovered.
    """
    known = contract_topic(name)
    if known is not None and type_name is None:
        return topics.message_class(known.type_name), topics.qos_profile(known.qos)
    type_name = type_name or discovered_type(node, name, wait_s)
    try:
        msg_type = topics.message_class(type_name)
    except (ImportError, AttributeError) as error:
        raise EchoError(f'{name}: message type {type_name} is not installed') from error
    if known is not None:
        return msg_type, topics.qos_profile(known.qos)
    return msg_type, offered_qos(node, name)


def parse_arguments(argv: list[str]) -> argparse.Namespace:
    """Parse the command line (ROS arguments removed)."""
    parser = argparse.ArgumentParser(prog='ros2 run maple_design echo', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('topic', help="the topic's absolute name ('/tracking/score')")
    parser.add_argument('message_type', nargs='?',
                        help="'pkg/msg/Type' (default: the contract's, else discovered)")
    parser.add_argument('--once', action='store_true', help='print one message and exit')
    parser.add_argument('--truncate-length', type=int, default=DEFAULT_TRUNCATE_LENGTH,
                        help='longest string or sequence shown whole (default 128)')
    parser.add_argument('--full-length', action='store_true', help='truncate nothing')
    parser.add_argument('--no-arr', action='store_true', help='sequences as their length only')
    parser.add_argument('--no-str', action='store_true', help='strings as their length only')
    parser.add_argument('--flow-style', action='store_true', help='one line per message')
    parser.add_argument('--wait', type=float, default=10.0,
                        help='longest wait for a publisher when the type must be discovered')
    args = parser.parse_args(argv)
    if not args.topic.startswith('/'):
        parser.error(f'topic must be an absolute name, got {args.topic}')
    return args


def echo(args: argparse.Namespace, ros_args: list[str]) -> int:
    """Print messages of `args.topic` until stopped (or one, with --once)."""
    options = EchoOptions(None if args.full_length else args.truncate_length, args.no_arr,
                          args.no_str, args.flow_style)
    try:
        refuse_recorded_only(args.topic)
    except EchoError as error:
        print(f'echo: {error}', file=sys.stderr)
        return 2
    rclpy.init(args=ros_args)
    try:
        with stopped_by_signals():
            node = rclpy.create_node('echo')
            msg_type, qos = subscription_of(node, args.topic, args.message_type, args.wait)
            printed = []

            def show(message: object) -> None:
                sys.stdout.write(echo_text(message, options))
                sys.stdout.flush()
                printed.append(True)

            node.create_subscription(msg_type, args.topic, show, qos)
            while rclpy.ok() and not (args.once and printed):
                rclpy.spin_once(node, timeout_sec=0.1)
        return 0
    except EchoError as error:
        print(f'echo: {error}', file=sys.stderr)
        return 2
    finally:
        shut_down()


def main(argv: list[str] | None = None) -> int:
    """Echo a topic; a topic that cannot be echoed is one line and exit status 2."""
    raw = sys.argv[1:] if argv is None else argv
    args = parse_arguments(rclpy.utilities.remove_ros_args(['echo', *raw])[1:])
    return echo(args, ['echo', *raw])


if __name__ == '__main__':
    sys.exit(main())
