"""Plays a lab of six robots around a real `deploy`: its tracking system, bridges, controllers.

    python deploy_driver.py --mission short.yaml --record DIR --out result.json
        [--interrupt-at STEP]

The lab is `lab_tracker_driver.LabStandIn` (robots standing still, tracked by vrpn, with the
topics of a bridge and a controller per robot). This process also listens on every robot's
driver topic /driver/<name>/cmd_vel, where deploy stops the wheels. With `--interrupt-at S`
it sends SIGINT to deploy's process group (as Ctrl-C in its terminal does) once /clock has
reached step S.

Writes JSON: deploy's exit status and output, whether any process it started outlived it, the
last step on /clock and the wall time it came, every Twist each driver got (wall time, linear
x, angular z), and the stand-in's scores.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from geometry_msgs.msg import Twist
import rclpy
from rclpy.executors import SingleThreadedExecutor

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from maple_controller.driver_bridge import driver_namespace  # noqa: E402
from maple_controller.ros.bridge_node import DRIVER_QOS  # noqa: E402
from support.lab_tracker_driver import LabStandIn, NAMES, ROS2  # noqa: E402

CHOCOLATE = ('--fsm-config --nstates 2 --s0 0 --rwm0 4 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.57 '
             '--s1 2 --n1 1 --n1x0 0 --c1x0 2 --p1x0 0.57')


def group_alive(group: int, wait_s: float = 10.0) -> bool:
    """Return True if a process of process group `group` still runs after `wait_s`."""
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline:
        try:
            os.killpg(group, 0)
        except ProcessLookupError:
            return False
        time.sleep(0.1)
    return True


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument('--mission', required=True)
    parser.add_argument('--record', required=True)
    parser.add_argument('--out', required=True)
    parser.add_argument('--interrupt-at', type=int, default=None)
    args = parser.parse_args()
    env = {**os.environ, 'RCUTILS_LOGGING_BUFFERED_STREAM': '0'}
    deploy = subprocess.Popen(
        [ROS2, 'run', 'maple_design', 'deploy', '--software', CHOCOLATE, '--mission',
         args.mission, '--robots', ','.join(NAMES), '--virtual-ground', '--seed', '5',
         '--record', args.record], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=env, start_new_session=True)
    rclpy.init()
    stand_in = LabStandIn('vrpn', -1, 0)
    twists: dict[str, list] = {name: [] for name in NAMES}
    clock = {'step': -1, 'at': None}

    def keeper(name: str):  # noqa: ANN202 - a subscription callback
        return lambda msg: twists[name].append([time.time(), msg.linear.x, msg.angular.z])

    for name in NAMES:
        stand_in.node.create_subscription(Twist, f'{driver_namespace(name)}/cmd_vel',
                                          keeper(name), DRIVER_QOS)
    executor = SingleThreadedExecutor()
    executor.add_node(stand_in.node)
    deadline, interrupted = time.monotonic() + 150, False
    while deploy.poll() is None and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.01)
        if stand_in.step > clock['step']:
            clock.update(step=stand_in.step, at=time.time())
        if (args.interrupt_at is not None and not interrupted
                and stand_in.step >= args.interrupt_at):
            os.killpg(deploy.pid, signal.SIGINT)
            interrupted = True
    if deploy.poll() is None:
        os.killpg(deploy.pid, signal.SIGKILL)
    end = time.monotonic() + 1.0  # the last zero commands still in flight
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.01)
    out, err = deploy.communicate(timeout=30)
    Path(args.out).write_text(json.dumps({
        'returncode': deploy.returncode, 'stdout': out, 'stderr': err, 'clock': clock,
        'group_left': group_alive(deploy.pid),
        'twists': twists, 'scores': stand_in.scores}))
    stand_in.node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
