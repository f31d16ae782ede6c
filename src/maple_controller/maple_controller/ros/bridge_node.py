"""`ros2 run maple_controller bridge`: an e-puck2 driver (epuck_ros2) on the RM1.1 contract.

One `BridgeNode` per robot. It listens to the driver's topics in the driver's namespace
(`/driver/<name>`; the driver's absolute /gs0 .. /gs2 remapped into it), and at every
control step, announced on /clock by the lab's tracker, publishes the robot's proximity,
light and (with a ground module) ground readings, stamped with the step, converted with the
robot's calibration. The controller's answer (<ns>/cmd_vel, TwistStamped) goes to the
driver's cmd_vel as the Twist that makes the driver run RM1.1's wheel speeds.

Safety: a watchdog stops the wheels (a zero Twist, repeated every control period) while the
driver's readings, the controller's commands or the control steps are older than two
control periods; on Ctrl-C or SIGTERM the wheels are stopped before the node exits. numba is
never imported: this runs on the robot's own computer.
"""

from __future__ import annotations

import signal
import sys
import threading
import time
from typing import Callable

from geometry_msgs.msg import Twist
import numpy as np
import rclpy
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import Illuminance, Range

from maple_controller import driver_bridge as bridge
from maple_controller import epuck2_driver as driver
from maple_controller.calibration import (
    Calibration,
    calibration_path,
    CalibrationError,
    load_calibration,
)
from maple_controller.contract import payloads
from maple_controller.driver_bridge import (  # noqa: F401 - re-exported for the nodes
    driver_namespace,
    driver_remappings,
)
from maple_controller.reference_model import CONTROL_PERIOD_S, SensorReadings
from maple_controller.ros import conversions, topics
from maple_controller.ros.shutdown import shut_down

DRIVER_QOS = QoSProfile(depth=driver.DRIVER_QUEUE_DEPTH)
"""The driver's QoS: rclcpp's default (reliable, volatile) with a depth of 1."""

WATCHDOG_PERIOD_S = CONTROL_PERIOD_S / 2
STOP_ACK_S = 1.0
"""The longest wait, on the way out, for the driver to acknowledge the last zero Twist."""


class BridgeNode(Node):
    """Bridges robot `robot` (contract index) named `name` in the lab.

    Subscriptions: /driver/<name>/ps0..7, ls0..7 (and gs0..2 with a ground module);
    /clock (the control steps); <ns>/cmd_vel (the controller's TwistStamped).
    Publishers: <ns>/proximity, <ns>/light (and <ns>/ground); /driver/<name>/cmd_vel (Twist).
    """

    def __init__(self, robot: int, name: str, calibration: Calibration, ground_module: bool,
                 wheel_distance_m: float, wheel_radius_m: float) -> None:
        """Create every endpoint of one robot's bridge."""
        super().__init__('bridge', namespace=topics.robot_namespace(robot),
                         start_parameter_services=False)
        self.robot, self.name, self.calibration = robot, name, calibration
        self.wheels = (wheel_distance_m, wheel_radius_m)
        self.sample = bridge.DriverSample(ground_module)
        self.last_command_s: float | None = None
        self.last_tick_s: float | None = None
        self.step = -1
        self.stopped_because: str | None = None
        namespace = driver_namespace(name)
        self._listen_to_driver(namespace)
        self._sensors = {t.name: self.create_publisher(t.msg_type, t.name, t.qos)
                         for t in (topics.PROXIMITY, topics.LIGHT)
                         + ((topics.GROUND,) if ground_module else ())}
        self._twist = self.create_publisher(Twist, f'{namespace}/cmd_vel', DRIVER_QOS)
        self.create_subscription(topics.CLOCK.msg_type, topics.CLOCK.name, self._on_clock,
                                 topics.CLOCK.qos)
        self.create_subscription(topics.CMD_VEL.msg_type, topics.CMD_VEL.name, self._on_command,
                                 topics.CMD_VEL.qos)
        self.create_timer(WATCHDOG_PERIOD_S, self.watch)

    def _listen_to_driver(self, namespace: str) -> None:
        def keeper(setter: Callable[[int, float, float], None], sensor: int, field: str
                   ) -> Callable[[object], None]:
            def keep(msg: object) -> None:
                try:
                    setter(sensor, getattr(msg, field), time.monotonic())
                except ValueError as error:
                    self.get_logger().error(f'{self.name}: {error}')
            return keep

        for i in range(driver.NUM_PROXIMITY):
            self.create_subscription(Range, f'{namespace}/ps{i}',
                                     keeper(self.sample.set_proximity, i, 'range'), DRIVER_QOS)
            self.create_subscription(Illuminance, f'{namespace}/ls{i}',
                                     keeper(self.sample.set_light, i, 'illuminance'), DRIVER_QOS)
        if self.sample.ground_module:
            for i in range(driver.NUM_GROUND):
                self.create_subscription(Range, f'{namespace}/gs{i}',
                                         keeper(self.sample.set_ground, i, 'range'), DRIVER_QOS)

    def _on_clock(self, msg: object) -> None:
        step = conversions.clock_to_step(msg)
        if step <= self.step:
            return
        self.step, self.last_tick_s = step, time.monotonic()
        if not self.sample.fresh(self.last_tick_s):
            return  # no readings, no command: the watchdog stops the wheels
        values = self.sample.readings(self.calibration)
        ground = values.ground if values.ground is not None else (0.0,) * driver.NUM_GROUND
        readings = SensorReadings(
            proximity=np.array([[values.proximity]]), light=np.array([[values.light]]),
            ground=np.array([[ground]]), rab_received=np.zeros((1, 1, 1), dtype=bool),
            rab_range_cm=np.zeros((1, 1, 1)), rab_bearing_rad=np.zeros((1, 1, 1)))
        sensed = payloads.readings_to_payloads(readings, 0, 0, step,
                                               topics.robot_frame(self.robot))
        for name, publisher in self._sensors.items():
            publisher.publish(conversions.payload_to_msg(getattr(sensed, name),
                                                         topics.PROXIMITY.msg_type))

    def _on_command(self, msg: object) -> None:
        try:
            step = conversions.stamp_to_step(msg.header.stamp, topics.CMD_VEL.name)
            command = conversions.msgs_to_wheel_command([msg])
        except ValueError as error:
            self.get_logger().error(f'{self.name}: command refused: {error}')
            return
        if step < self.step - 1:
            return  # answers a step already two periods old
        self.last_command_s = time.monotonic()
        if self.stop_reason() is None:
            left, right = command.wheel_speeds()[0, 0]
            self.drive(*driver.wheel_speeds_to_twist(float(left), float(right), *self.wheels))

    def stop_reason(self) -> str | None:
        """Why the wheels must stop now (`driver_bridge.stop_reason`), or None."""
        now = time.monotonic()
        return bridge.stop_reason(now, self.sample.fresh(now), self.last_command_s,
                                  self.last_tick_s)

    def watch(self) -> None:
        """Stop the wheels while anything is stale; say so when the reason changes."""
        reason = self.stop_reason()
        if reason is not None:
            self.stop_wheels()
        if reason != self.stopped_because and self.step >= 0:
            self.get_logger().warning(f'{self.name}: wheels stopped: {reason}' if reason else
                                      f'{self.name}: driving again at step {self.step}')
        self.stopped_because = reason

    def drive(self, linear_m_s: float, angular_rad_s: float) -> None:
        """Send the driver one Twist."""
        twist = Twist()
        twist.linear.x, twist.angular.z = float(linear_m_s), float(angular_rad_s)
        self._twist.publish(twist)

    def stop_wheels(self) -> None:
        """Send the driver a zero Twist."""
        self.drive(0.0, 0.0)

    def wheels_acknowledged(self, timeout_s: float) -> bool:
        """Wait up to `timeout_s` for the driver to acknowledge every Twist sent."""
        return self._twist.wait_for_all_acked(Duration(seconds=timeout_s))


def bridge_nodes(host: Node) -> list[BridgeNode]:
    """Create the bridges the host's parameters ask for.

    Parameters (of the process):
        robot (int): the contract index of the first robot (default 0).
        names (string): the lab names of the consecutive robots bridged, comma-separated
            ('epuck_01,epuck_02'); required.
        calibration (string): a folder holding `<name>.yaml` for every robot; '' runs every
            robot on the defaults of an uncalibrated e-puck2.
        ground_module (bool): the robots carry the ground module (default true; else the
            lab's virtual ground sensor answers <ns>/ground).
        wheel_distance, wheel_radius (double): the driver's parameters of the same names.
    """
    value = {name: host.declare_parameter(name, default).value for name, default in (
        ('robot', 0), ('names', ''), ('calibration', ''), ('ground_module', True),
        ('wheel_distance', driver.WHEEL_DISTANCE_M), ('wheel_radius', driver.WHEEL_RADIUS_M))}
    names = [n.strip() for n in value['names'].split(',') if n.strip()]
    if not names:
        raise ValueError('parameter names (the lab names of the robots) is required')
    if value['robot'] < 0:
        raise ValueError(f'parameter robot must be >= 0, got {value["robot"]}')
    folder = value['calibration']
    return [BridgeNode(value['robot'] + k, name,
                       load_calibration(calibration_path(folder, name) if folder else ''),
                       bool(value['ground_module']), float(value['wheel_distance']),
                       float(value['wheel_radius'])) for k, name in enumerate(names)]


def main(args: list[str] | None = None) -> int:
    """Bridge the robots until Ctrl-C or SIGTERM; stop their wheels on the way out.

    rclpy's own signal handler would shut the context down before a last message could go
    out, so this process takes the signals itself.
    """
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = threading.Event()
    for signal_number in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signal_number, lambda *_: stop.set())
    host = rclpy.create_node('bridge_host')
    try:
        nodes = bridge_nodes(host)
    except (CalibrationError, ValueError) as error:
        print(f'bridge: {error}', file=sys.stderr)
        shut_down()
        return 2
    host.destroy_node()
    executor = SingleThreadedExecutor()
    for node in nodes:
        executor.add_node(node)
    try:
        while not stop.is_set():
            executor.spin_once(timeout_sec=0.05)
    finally:
        for node in nodes:
            node.stop_wheels()  # the driver keeps the last command it was sent
        for node in nodes:
            node.wheels_acknowledged(STOP_ACK_S)
        shut_down()
    return 0


if __name__ == '__main__':
    sys.exit(main())
