"""Plays an e-puck2's driver and the operator around a real `calibrate` process.

    python calibrate_driver.py --folder DIR --out result.json

This process publishes, every 64 ms, what epuck_ros2 publishes for robot epuck_03 in
/driver/epuck_03 (ps0..7 and gs0..2 as `Range`, ls0..7 as `Illuminance`), through the
driver's own tables. It reads `calibrate`'s instructions; at each one it sets the robot up
(the phase's raw values in `PHASE_VALUES`), lets them reach `calibrate`, and presses Enter.
Writes JSON: the instructions seen, the output, and the exit status.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import queue
import subprocess
import sys
import threading
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import Illuminance, Range

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run as a script

from maple_controller import epuck2_driver as driver  # noqa: E402
from maple_controller.ros.bridge_node import driver_namespace, DRIVER_QOS  # noqa: E402
from support import epuck2_driver_model as model  # noqa: E402

ROS2 = str(Path(__file__).resolve().parents[2] / 'ros2_ws' / 'bin' / 'ros2')
ROBOT = 'epuck_03'
QUIET = {'ps': [120 + k for k in range(8)], 'ls': [3900] * 8, 'gs': [700, 700, 700]}
PHASE_VALUES = [
    {},                                                  # nothing near
    {'ps': [2400 + 20 * k for k in range(8)]},           # an obstacle (here: everywhere)
    {'ls': [3950] * 8},                                  # lamp off
    {'ls': [3950] * 4 + [900] * 4},                      # lamp on
    {'gs': [310, 305, 300]},                             # black floor
    {'gs': [960, 980, 1000]},                            # white floor
]


class DriverStandIn:
    """The driver's sensor topics, publishing the current raw values every 64 ms."""

    def __init__(self) -> None:
        self.node = rclpy.create_node('epuck_driver', namespace=driver_namespace(ROBOT))
        self.values = {kind: list(values) for kind, values in QUIET.items()}
        self.publishers = {
            'ps': [self.node.create_publisher(Range, f'ps{i}', DRIVER_QOS) for i in range(8)],
            'ls': [self.node.create_publisher(Illuminance, f'ls{i}', DRIVER_QOS)
                   for i in range(8)],
            'gs': [self.node.create_publisher(Range, f'gs{i}', DRIVER_QOS) for i in range(3)]}
        self.node.create_timer(model.DRIVER_PERIOD_S, self.publish)

    def publish(self) -> None:
        for i, publisher in enumerate(self.publishers['ps']):
            publisher.publish(Range(range=driver.intensity_to_range(self.values['ps'][i])))
        for i, publisher in enumerate(self.publishers['ls']):
            publisher.publish(Illuminance(illuminance=float(self.values['ls'][i])))
        for i, publisher in enumerate(self.publishers['gs']):
            publisher.publish(Range(range=driver.ground_raw_to_range(self.values['gs'][i])))


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument('--folder', required=True)
    parser.add_argument('--out', required=True)
    args = parser.parse_args()
    rclpy.init()
    stand_in = DriverStandIn()
    executor = SingleThreadedExecutor()
    executor.add_node(stand_in.node)
    calibrate = subprocess.Popen(
        [ROS2, 'run', 'maple_controller', 'calibrate', '--robot', ROBOT, '--calibration',
         args.folder, '--still', '0.5', '--obstacle', '0.5'],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        bufsize=1)
    lines: queue.Queue[str] = queue.Queue()
    threading.Thread(target=lambda: [lines.put(line) for line in calibrate.stdout],
                     daemon=True).start()
    seen, instructions = [], []
    deadline = time.monotonic() + 60
    while calibrate.poll() is None and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.01)
        try:
            line = lines.get_nowait()
        except queue.Empty:
            continue
        seen.append(line)
        if line.startswith('['):
            phase = len(instructions)
            instructions.append(line.strip())
            stand_in.values = {kind: list(PHASE_VALUES[phase].get(kind, QUIET[kind]))
                               for kind in QUIET}
            settle = time.monotonic() + 0.3  # the new values reach calibrate first
            while time.monotonic() < settle:
                executor.spin_once(timeout_sec=0.01)
            calibrate.stdin.write('\n')
            calibrate.stdin.flush()
    if calibrate.poll() is None:
        calibrate.terminate()
    returncode = calibrate.wait(10)
    time.sleep(0.2)
    while not lines.empty():
        seen.append(lines.get_nowait())
    Path(args.out).write_text(json.dumps({'instructions': instructions, 'output': ''.join(seen),
                                          'returncode': returncode}))
    stand_in.node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
