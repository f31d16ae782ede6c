"""A lab trial's processes on the lab computer, run to the end, every wheel stopped after.

Starts what `deploy.plan.lab_nodes` lists (the tracker, the recorder and live view if asked,
the lab tracker) on this shell's ROS_DOMAIN_ID and DDS settings, since the robots are on the
lab's network; listens to /tracking/score until the tracker has scored the whole trial; then,
however the trial ended (its last step, a process that died, Ctrl-C), publishes zero wheel
commands straight to every robot's driver for `STOP_S` and stops every process (the recorder
with SIGINT, so the recording is finished).
"""

from __future__ import annotations

import os
from pathlib import Path
import time

from geometry_msgs.msg import Twist
from rclpy.node import Node

from maple_controller.driver_bridge import driver_namespace
from maple_controller.ros.bridge_node import DRIVER_QOS
from maple_design.deploy.plan import NodeLaunch
from maple_design.ros.graph_runner import GraphError, GraphProcesses, ScoreListener

STOP_S = 1.0
STOP_PERIOD_S = 0.05
"""Zero commands go to every driver every 50 ms for a second once the trial is over."""
TRACKER_UP_S = 60.0
PERSISTENT = ('recorder', 'live_view')


class WheelStopper:
    """Zero `cmd_vel` Twists for every robot's driver, published from the launcher's node."""

    def __init__(self, node: Node, names: tuple[str, ...]) -> None:
        """Create one publisher per robot on /driver/<name>/cmd_vel (the driver's QoS)."""
        self._publishers = [node.create_publisher(Twist, f'{driver_namespace(name)}/cmd_vel',
                                                  DRIVER_QOS) for name in names]

    def stop_all(self, listener: ScoreListener, duration_s: float = STOP_S) -> None:
        """Publish a zero Twist to every driver every `STOP_PERIOD_S` for `duration_s`."""
        deadline = time.monotonic() + duration_s
        while time.monotonic() < deadline:
            for publisher in self._publishers:
                publisher.publish(Twist())
            listener.executor.spin_once(timeout_sec=STOP_PERIOD_S)


def domain_id() -> int:
    """Return this shell's ROS_DOMAIN_ID (0 when unset), which the robots share."""
    text = os.environ.get('ROS_DOMAIN_ID', '0') or '0'
    if not text.isdigit() or not 0 <= int(text) <= 232:
        raise GraphError(f"ROS_DOMAIN_ID must be a number in 0..232, got '{text}'")
    return int(text)


def run_trial(nodes: list[NodeLaunch], names: tuple[str, ...], duration_steps: int,
              log_dir: Path, timeout_s: float) -> float:
    """Run the lab computer's side of a trial; return its final score.

    Raises:
        GraphError: naming the process that failed (with the last lines of its log, in
            `log_dir`), or the time-out; the wheels are stopped first.
        KeyboardInterrupt: on Ctrl-C, once the wheels are stopped and the processes ended.
    """
    domain = domain_id()
    graph = GraphProcesses(domain, log_dir, host_only=False)
    listener = ScoreListener(domain, duration_steps, rclpy_signals=False)
    stopper = WheelStopper(listener.node, names)
    try:
        for launch in nodes:
            if launch.name in PERSISTENT:
                graph.persistent.add(launch.name)
            graph.start(launch.name, launch.package, launch.executable,
                        **dict(launch.parameters))
            if launch.name == 'tracker':
                listener.wait_for_tracker(graph, TRACKER_UP_S)
        return listener.final_score(graph, timeout_s)
    finally:
        stopper.stop_all(listener)
        listener.close()
        graph.stop()
