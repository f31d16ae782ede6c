"""`ros2 run maple_controller calibrate --robot NAME`: one e-puck2's calibration, guided.

Runs on the robot's computer beside its driver (in /driver/<name>, as the bridge expects).
It walks the operator through the phases of `calibration_session` at the terminal, records
the driver's raw values in each, and writes `<folder>/<name>.yaml`, the file the bridge
reads with `-p calibration:=<folder>`. A robot with no file runs on the defaults of an
uncalibrated e-puck2 (`calibration.DEFAULT_CALIBRATION`).

    ros2 run maple_controller calibrate --robot epuck_01 [--calibration FOLDER]
        [--no-ground-module] [--still S] [--obstacle S]
    ros2 run maple_controller calibrate --robot epuck_01 --check [--calibration FOLDER]

`--check` reads the robot's file and says what the bridge will run it on, or the one line
that says what is wrong with it. Every user mistake is one line and exit status 2.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from pathlib import Path
import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args
from sensor_msgs.msg import Illuminance, Range

from maple_controller import calibration_session as session
from maple_controller import driver_bridge as bridge
from maple_controller import epuck2_driver as driver
from maple_controller.calibration import (
    Calibration,
    calibration_path,
    calibration_to_text,
    CalibrationError,
    load_calibration,
)
from maple_controller.reference_model import CONTROL_PERIOD_S
from maple_controller.ros.bridge_node import driver_namespace, DRIVER_QOS
from maple_controller.ros.shutdown import shut_down

DRIVER_WAIT_S = 10.0
"""The longest wait for the driver's first complete readings."""


class UsageError(ValueError):
    """A command line or an output folder that cannot be used: one line for the user."""


class TerminalOperator:
    """The operator at this terminal: instructions printed, Enter read from stdin."""

    def tell(self, text: str) -> None:
        """Print one line of guidance."""
        print(text, flush=True)

    def wait_until_ready(self, instruction: str) -> None:
        """Print the instruction; return once Enter is pressed."""
        print(instruction, flush=True)
        input('Press Enter when ready. ')


class DriverRecorder:
    """The driver's raw values of one robot, sampled once per control period."""

    def __init__(self, name: str, ground_module: bool) -> None:
        """Subscribe to the driver's ps, ls (and gs) topics in /driver/<name>."""
        self.node = rclpy.create_node('calibrate', start_parameter_services=False)
        self.sample = bridge.DriverSample(ground_module)
        self._executor = SingleThreadedExecutor()
        self._executor.add_node(self.node)
        namespace = driver_namespace(name)
        for i in range(driver.NUM_PROXIMITY):
            self._listen(Range, f'{namespace}/ps{i}', self.sample.set_proximity, i, 'range')
            self._listen(Illuminance, f'{namespace}/ls{i}', self.sample.set_light, i,
                         'illuminance')
        if ground_module:
            for i in range(driver.NUM_GROUND):
                self._listen(Range, f'{namespace}/gs{i}', self.sample.set_ground, i, 'range')

    def _listen(self, msg_type: type, topic: str, setter: Callable[[int, float, float], None],
                sensor: int, field: str) -> None:
        def keep(msg: object) -> None:
            try:
                setter(sensor, getattr(msg, field), time.monotonic())
            except ValueError as error:
                self.node.get_logger().error(f'{topic}: {error}')
        self.node.create_subscription(msg_type, topic, keep, DRIVER_QOS)

    def wait_for_driver(self, timeout_s: float) -> bool:
        """Spin until every awaited driver topic has been heard; False after `timeout_s`."""
        deadline = time.monotonic() + timeout_s
        while not self.sample.fresh(time.monotonic()):
            if time.monotonic() > deadline:
                return False
            self._executor.spin_once(timeout_sec=0.05)
        return True

    def record(self, sensors: str, duration_s: float) -> list[list[float]]:
        """Return group `sensors`' raw values once per control period over `duration_s`."""
        samples: list[list[float]] = []
        end = next_sample = time.monotonic()
        end += duration_s
        while (now := time.monotonic()) < end:
            if now >= next_sample:
                raw = self.sample.fresh_raw(sensors, now)
                if raw is not None:
                    samples.append(raw)
                next_sample += CONTROL_PERIOD_S
            self._executor.spin_once(timeout_sec=min(0.01, max(0.0, next_sample - now)))
        return samples

    def close(self) -> None:
        """Destroy the node."""
        self._executor.shutdown()
        self.node.destroy_node()


class _Parser(argparse.ArgumentParser):
    """argparse, with a mistake raised as one `UsageError` line instead of usage and exit."""

    def error(self, message: str) -> None:  # type: ignore[override]
        """Raise the mistake as a `UsageError`."""
        raise UsageError(message)


def parse_arguments(argv: Sequence[str]) -> argparse.Namespace:
    """Return the command line's options; a bad one raises `UsageError` (one line)."""
    parser = _Parser(prog='calibrate', description='Calibrate one e-puck2, phase by phase.')
    parser.add_argument('--robot', required=True, help="the robot's lab name, as its driver's")
    parser.add_argument('--calibration', default='calibration',
                        help="the folder of calibration files (the bridge's parameter)")
    parser.add_argument('--no-ground-module', dest='ground_module', action='store_false',
                        help='the robot has no ground module: no floor phases')
    parser.add_argument('--still', type=float, default=3.0, help='seconds per still phase')
    parser.add_argument('--obstacle', type=float, default=20.0,
                        help='seconds for taking the obstacle round the robot')
    parser.add_argument('--check', action='store_true',
                        help="read the robot's file and say what the bridge runs it on")
    args = parser.parse_args(argv)
    if not args.robot or '/' in args.robot:
        raise UsageError(f'--robot: expected a robot name, got {args.robot!r}')
    for option in ('still', 'obstacle'):
        if not getattr(args, option) > 0:
            raise UsageError(f'--{option}: expected a duration > 0 s, got '
                             f'{getattr(args, option)}')
    return args


def check(folder: str, robot: str) -> str:
    """Say what the bridge runs `robot` on with `-p calibration:=<folder>`.

    Raises:
        CalibrationError: one line naming the file and the field at fault.
    """
    path = calibration_path(folder, robot)
    calibration = load_calibration(path)
    if calibration.robot not in ('', robot):
        raise CalibrationError(f"{path}: field robot: the file is {calibration.robot}'s, "
                               f"not {robot}'s")
    return (f'{path}: proximity {min(calibration.proximity_min):g}..'
            f'{max(calibration.proximity_max):g}, light base {min(calibration.light_base):g}..'
            f'{max(calibration.light_base):g}, ground black {max(calibration.ground_black):g} '
            f'white {min(calibration.ground_white):g}')


def write_calibration(calibration: Calibration, folder: str) -> Path:
    """Write the calibration to `<folder>/<robot>.yaml` (the folder is made if needed).

    Raises:
        UsageError: when the folder or file cannot be written, naming it.
    """
    path = calibration_path(folder, calibration.robot)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(calibration_to_text(calibration), encoding='utf-8')
    except OSError as error:
        raise UsageError(f'{path}: cannot write the calibration: '
                         f'{error.strerror or error}') from None
    return path


def run_calibration(args: argparse.Namespace, operator: session.Operator,
                    recorder: session.Recorder) -> Path:
    """Guide the phases with `operator`, record with `recorder`, write the file; its path.

    Raises:
        CalibrationError: when the recordings give no usable bounds (naming the phase).
        UsageError: when the file cannot be written.
    """
    phases = session.calibration_phases(args.robot, args.ground_module, args.still,
                                        args.obstacle)
    calibration = session.calibrate(args.robot, phases, operator, recorder)
    path = write_calibration(calibration, args.calibration)
    operator.tell(f'wrote {path}; run the bridge with -p calibration:={args.calibration}')
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command: 0 once written, 2 on a user mistake, 1 when the driver is silent."""
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = parse_arguments(remove_ros_args(['calibrate', *argv])[1:])
        if args.check:
            print(check(args.calibration, args.robot))
            return 0
    except (UsageError, CalibrationError) as error:
        print(f'calibrate: {error}', file=sys.stderr)
        return 2
    rclpy.init(args=['calibrate', *argv], signal_handler_options=SignalHandlerOptions.NO)
    recorder = DriverRecorder(args.robot, args.ground_module)
    try:
        if not recorder.wait_for_driver(DRIVER_WAIT_S):
            print(f"calibrate: no readings from {args.robot}'s driver on "
                  f'{driver_namespace(args.robot)}/ps0 .. within {DRIVER_WAIT_S:g} s; is it '
                  'running in that namespace?', file=sys.stderr)
            return 1
        run_calibration(args, TerminalOperator(), recorder)
    except (UsageError, CalibrationError) as error:
        print(f'calibrate: {error}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, EOFError):
        print('calibrate: stopped; nothing written', file=sys.stderr)
        return 1
    finally:
        recorder.close()
        shut_down()
    return 0


if __name__ == '__main__':
    sys.exit(main())
