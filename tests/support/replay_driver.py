"""Subscribes (raw) to every topic of a recording, runs `ros2 run maple_design replay` on it,
and saves what arrived per topic.

    python replay_driver.py RECORDING --out received.json [--rate 20]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import subprocess
import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor

from maple_design.recording.mcap_reading import read_recording
from maple_design.ros.replay_node import channel_qos, message_class, playable_channels

ROS2 = str(Path(__file__).resolve().parents[2] / 'ros2_ws' / 'bin' / 'ros2')


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument('recording')
    parser.add_argument('--out', required=True)
    parser.add_argument('--rate', default='20')
    args = parser.parse_args()
    rclpy.init()
    node = rclpy.create_node('replay_driver')
    received: dict[str, list[str]] = {}
    for channel in playable_channels(read_recording(Path(args.recording)))[0]:
        def keep(data: bytes, topic: str = channel.topic) -> None:
            received.setdefault(topic, []).append(data.hex())
        node.create_subscription(message_class(channel.type_name), channel.topic, keep,
                                 channel_qos(channel), raw=True)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    replay = subprocess.Popen([ROS2, 'run', 'maple_design', 'replay', args.recording,
                               '--rate', args.rate, '--wait', '10'],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    while replay.poll() is None:
        executor.spin_once(timeout_sec=0.02)
    grace = time.monotonic() + 1.0
    while time.monotonic() < grace:
        executor.spin_once(timeout_sec=0.02)
    Path(args.out).write_text(json.dumps({'received': received, 'output': replay.stdout.read(),
                                          'returncode': replay.returncode}))
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
