"""`ros2 run maple_design check`: proves this installation works end to end.

Checks that DDS is kept on this host, that every package of the suite is in the ament index
with its executables, and sends one step of every topic of the contract, for a whole swarm,
through DDS and back, comparing what arrives with what was sent bit for bit; then that every
DDS socket of this process is bound to loopback.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

from ament_index_python.packages import get_package_prefix, PackageNotFoundError
import rclpy
from rclpy.executors import SingleThreadedExecutor

from maple_controller.ros.topics import all_topic_names
from maple_design.ros.contract_loopback import (
    ContractPublisher,
    ContractSubscriber,
    differences,
    synthetic_contract_step,
)
from maple_design.ros.dds_scope import (
    host_only_environment,
    is_loopback,
    loopback_profile,
    udp_sockets,
)

SUITE_PACKAGES = ('maple_controller', 'maple_sim', 'maple_tracking', 'maple_design')


def check_environment() -> list[str]:
    """Return the problems of the environment (empty when DDS stays local and all is found)."""
    problems = []
    if os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE') != host_only_environment(os.environ).get(
            'ROS_AUTOMATIC_DISCOVERY_RANGE'):
        problems.append('ROS_AUTOMATIC_DISCOVERY_RANGE is not LOCALHOST, nor SYSTEM_DEFAULT with '
                        'the loopback profile: DDS could leave this machine (enter the '
                        'environment with ros2_ws/enter)')
    if loopback_profile(os.environ) is None:
        print('  DDS profile: none, so DDS sockets are bound to every interface '
              '(ros2_ws/env.sh exports ros2_ws/fastdds-loopback.xml)')
    for package in SUITE_PACKAGES:
        try:
            print(f'  {package}: {get_package_prefix(package)}')
        except PackageNotFoundError:
            problems.append(f'package {package} is not in the ament index (run ros2_ws/bootstrap)')
    return problems


def loopback(num_robots: int, seed: int, timeout_s: float) -> list[str]:
    """Send one contract step through DDS inside this process; return what differed."""
    rclpy.init()
    try:
        publisher, subscriber = ContractPublisher(num_robots), ContractSubscriber(num_robots)
        executor = SingleThreadedExecutor()
        executor.add_node(publisher)
        executor.add_node(subscriber)
        sent = synthetic_contract_step(seed, num_robots, step=seed % 1000)
        deadline = time.monotonic() + timeout_s
        while not subscriber.complete():
            if time.monotonic() > deadline:
                return [f'timed out after {timeout_s} s waiting for every topic']
            if publisher.all_matched():
                publisher.publish_step(sent)
            executor.spin_once(timeout_sec=0.1)
        return differences(sent, subscriber.decoded()) + sockets_off_loopback()
    finally:
        rclpy.try_shutdown()


def sockets_off_loopback() -> list[str]:
    """Return a problem for each UDP socket of this process bound to a non-loopback address."""
    outside = [f'{address}:{port}' for address, port in udp_sockets(os.getpid())
               if not is_loopback(address)]
    if not outside or loopback_profile(os.environ) is None:
        return []  # without the profile (reported above) every interface is expected
    return [f'DDS sockets bound beyond loopback: {", ".join(outside)}']


def main(argv: list[str] | None = None) -> int:
    """Run the checks; exit status 0 when all pass."""
    parser = argparse.ArgumentParser(prog='ros2 run maple_design check', description=__doc__)
    parser.add_argument('--robots', type=int, default=20, help='swarm size (default 20)')
    parser.add_argument('--seed', type=int, default=1, help='seed of the values sent')
    parser.add_argument('--timeout', type=float, default=20.0, help='seconds to wait for DDS')
    raw = sys.argv[1:] if argv is None else argv
    args = parser.parse_args(rclpy.utilities.remove_ros_args(['check', *raw])[1:])
    if not 1 <= args.robots <= 100:
        parser.error(f'--robots must be in [1, 100], got {args.robots}')
    print('packages:')
    problems = check_environment()
    if not problems:
        started = time.monotonic()
        problems = loopback(args.robots, args.seed, args.timeout)
        print(f'contract loopback: {len(all_topic_names(args.robots))} topics of '
              f'{args.robots} robots through DDS in {time.monotonic() - started:.2f} s')
    for problem in problems:
        print(f'FAILED: {problem}', file=sys.stderr)
    if not problems:
        print('all checks passed: every message arrived bit for bit')
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
