"""The controller node answers recorded RM1.1 readings with the core's commands, bit for bit.

Issue 4, "Done when": a closed-loop episode of 3 robots is run by the cores (`BatchSimulation`
driven by `make_controller`) and recorded to MCAP by the project's `EpisodeRecorder`, the
bytes a graph episode would carry. This file, run as a script inside a loopback network
namespace, is the driver: it starts the real `controller` executable in two processes
(robot 0 alone, robots 1-2 hosted together), publishes each recorded step's sensor messages
on every robot's RM1.1 topics (stamped with their step), waits for every robot's cmd_vel
answer before the next step (lockstep), and saves the answers. The test then checks them
against `make_controller(...).step` on the readings decoded from the same messages.

    python test_controller_node_replay.py --recording run.mcap --robots 3 \
        --software '--fsm-config ...' --seed 5 --out answers.npz
"""

from __future__ import annotations

import argparse
from functools import partial
import importlib.resources
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor

from maple_controller.execution.controller import make_controller
from maple_controller.reference_model import SensorReadings, WheelCommand
from maple_controller.ros import conversions, topics
from maple_controller.software.source import load_software
from maple_design.recording.episode_recording import EpisodeRecorder, read_messages
from maple_sim.arena.markers import arena_markers
from maple_sim.arena.mission import load_mission
from maple_sim.simulation import BatchSimulation

REPOSITORY = Path(__file__).resolve().parents[2]
ROS2 = str(REPOSITORY / 'ros2_ws' / 'bin' / 'ros2')
ROBOTS, STEPS, SEED = 3, 30, 5
HOSTS = ((0, 1), (1, 2))
"""(first robot, count) of each controller process: one robot alone, two hosted together."""
STARTUP_TIMEOUT_S, STEP_TIMEOUT_S = 90.0, 30.0

MAPLE = ('--bt-config --nroot 3 --nchildroot 2 --n0 0 --nchild0 2 --n00 6 --c00 5 '
         '--p00 0.5 --n01 5 --a01 0 --rwm01 10 --p01 0 --n1 0 --nchild1 2 --n10 6 --c10 0 '
         '--p10 0.9 --n11 5 --a11 2 --p11 0')
CHOCOLATE = ('--fsm-config --nstates 3 --s0 0 --rwm0 10 --n0 1 --n0x0 1 --c0x0 5 --p0x0 0.2 '
             '--s1 2 --n1 1 --n1x0 0 --c1x0 5 --p1x0 0.3 --s2 4 --att2 3 --n2 1 --n2x0 0 '
             '--c2x0 3 --p2x0 1 --w2x0 5')
EVOSTICK = ('--nn-config --ninputs 24 --noutputs 2 --weights '
            + ' '.join(f'{w:.3f}' for w in np.linspace(-4.5, 4.5, 50)[::-1] * np.tile(
                [1.0, -0.6], 25)))
SENSOR_NAMES = tuple(topic.name for topic in topics.ROBOT_SENSOR_TOPICS)


# --- the recording (test side) ---------------------------------------------------------------

def small_mission(folder: Path) -> Path:
    """Foraging with 3 robots started close together near the nest, in sight of the light."""
    text = (importlib.resources.files('maple_sim') / 'missions' / 'foraging.yaml').read_text()
    text = text.replace('count: 20', f'count: {ROBOTS}').replace(
        'placement_disc: {center: [0.0, 0.0], radius: 1.2}',
        'placement_disc: {center: [0.0, -0.3], radius: 0.3}')
    path = folder / 'foraging-3.yaml'
    path.write_text(text)
    return path


def record_episode(path: Path, mission_path: Path, software: str) -> list[WheelCommand]:
    """Run the cores in closed loop for STEPS steps; record readings and commands to MCAP."""
    mission = load_mission(mission_path)
    simulation = BatchSimulation()
    readings = simulation.reset(mission, [SEED])
    controller = make_controller([load_software(software)], num_robots=ROBOTS)
    controller.reset([SEED])
    recorder = EpisodeRecorder(path, ROBOTS, arena_markers(mission))
    commands = []
    for step in range(STEPS):
        command = controller.step(readings, step)
        recorder.record_sensing(step, readings, 0)
        recorder.record_commands(step, command, 0)
        commands.append(command)
        readings = simulation.step(command)
    recorder.close()
    return commands


def recorded_sensing(path: Path) -> dict[int, dict[int, dict[str, object]]]:
    """Return the recorded sensor messages by step, robot and topic name."""
    namespaces = {topics.robot_namespace(robot): robot for robot in range(ROBOTS)}
    sensed: dict[int, dict[int, dict[str, object]]] = {}
    wanted = frozenset(topic.in_namespace(namespace) for namespace in namespaces
                       for topic in topics.ROBOT_SENSOR_TOPICS)
    for record in read_messages(path, wanted):
        namespace, name = record.topic.rsplit('/', 1)
        msg = conversions.payload_to_msg(record.payload, topics.PROXIMITY.msg_type)
        step = conversions.stamp_to_step(msg.header.stamp)
        sensed.setdefault(step, {}).setdefault(namespaces[namespace], {})[name] = msg
    return sensed


def recorded_readings(path: Path) -> list[SensorReadings]:
    """Return each step's (1, N) readings decoded from the recorded messages, as a node does."""
    sensed = recorded_sensing(path)
    return [conversions.msgs_to_readings(
        [conversions.RobotSensorMessages(**sensed[step][robot]) for robot in range(ROBOTS)],
        ROBOTS) for step in sorted(sensed)]


def core_commands(software: str, sequence: list[SensorReadings]) -> tuple[np.ndarray, ...]:
    """Return (T, N) linear and angular velocities of `make_controller(...).step`."""
    controller = make_controller([load_software(software)], num_robots=ROBOTS)
    controller.reset([SEED])
    commands = [controller.step(readings, step) for step, readings in enumerate(sequence)]
    return (np.array([c.linear_m_s[0] for c in commands]),
            np.array([c.angular_rad_s[0] for c in commands]))


# --- the driver (script side) ----------------------------------------------------------------

class ReadingsPlayer:
    """Publishes recorded sensor messages on every robot's topics and collects the answers."""

    def __init__(self, num_robots: int) -> None:
        self.node = rclpy.create_node('recorded_readings_player')
        self.answers: dict[tuple[int, int], object] = {}
        self.received = 0
        self.publishers = {}
        self.subscriptions = []
        for robot in range(num_robots):
            namespace = topics.robot_namespace(robot)
            for topic in topics.ROBOT_SENSOR_TOPICS:
                self.publishers[robot, topic.name] = self.node.create_publisher(
                    topic.msg_type, topic.in_namespace(namespace), topic.qos)
            self.subscriptions.append(self.node.create_subscription(
                topics.CMD_VEL.msg_type, topics.CMD_VEL.in_namespace(namespace),
                partial(self._keep, robot), topics.CMD_VEL.qos))
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)

    def _keep(self, robot: int, msg: object) -> None:
        self.answers[robot, conversions.stamp_to_step(msg.header.stamp)] = msg
        self.received += 1

    def connected(self) -> bool:
        return (all(p.get_subscription_count() > 0 for p in self.publishers.values())
                and all(s.get_publisher_count() > 0 for s in self.subscriptions))

    def spin_until(self, done, timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while not done():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.05)
        return True

    def play(self, step: int, sensed: dict[int, dict[str, object]]) -> bool:
        """Publish one step's messages of every robot; wait for every robot's answer."""
        for robot, messages in sorted(sensed.items()):
            for name in SENSOR_NAMES:
                self.publishers[robot, name].publish(messages[name])
        return self.spin_until(
            lambda: all((robot, step) in self.answers for robot in sensed), STEP_TIMEOUT_S)


def start_controllers(software: str, num_robots: int, seed: int,
                      logs: Path) -> list[subprocess.Popen]:
    """Start one `ros2 run maple_controller controller` process per entry of HOSTS."""
    processes = []
    for first, count in HOSTS:
        log = open(logs / f'controller-{first}.log', 'w')  # noqa: SIM115 - closed below
        processes.append(subprocess.Popen(
            [ROS2, 'run', 'maple_controller', 'controller', '--ros-args',
             '-p', f'robot:={first}', '-p', f'count:={count}', '-p', f'robots:={num_robots}',
             '-p', f'software:="{software}"', '-p', f'seed:={seed}'],
            stdout=log, stderr=subprocess.STDOUT))
        log.close()
    return processes


def stop(processes: list[subprocess.Popen]) -> list[int]:
    """Stop the processes with SIGINT (SIGKILL after 20 s); return their exit codes."""
    for process in processes:
        if process.poll() is None:
            process.send_signal(signal.SIGINT)
    codes = []
    for process in processes:
        try:
            codes.append(process.wait(timeout=20))
        except subprocess.TimeoutExpired:
            process.kill()
            codes.append(process.wait())
    return codes


def replay(arguments: argparse.Namespace) -> int:
    """Play the recording to the controller processes in lockstep; save their answers."""
    sensed = recorded_sensing(Path(arguments.recording))
    player = ReadingsPlayer(arguments.robots)
    logs = Path(arguments.out).parent
    processes = start_controllers(arguments.software, arguments.robots, arguments.seed, logs)
    played = []
    try:
        if not player.spin_until(player.connected, STARTUP_TIMEOUT_S):
            print('driver: the controllers never connected', file=sys.stderr)
            return 1
        player.spin_until(lambda: False, 1.0)  # let both sides finish matching
        for step in sorted(sensed):
            if not player.play(step, sensed[step]):
                print(f'driver: no complete answer to step {step}', file=sys.stderr)
                break
            played.append(step)
    finally:
        codes = stop(processes)
    answers = [[player.answers[robot, step] for robot in range(arguments.robots)]
               for step in played]
    np.savez(arguments.out, steps=np.array(played), exit_codes=np.array(codes),
             linear=np.array([[m.twist.linear.x for m in row] for row in answers]),
             angular=np.array([[m.twist.angular.z for m in row] for row in answers]),
             frames=np.array([[m.header.frame_id for m in row] for row in answers]),
             extra=np.array(player.received - len(played) * arguments.robots))
    return 0 if len(played) == len(sensed) else 1


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--recording', required=True)
    parser.add_argument('--robots', type=int, required=True)
    parser.add_argument('--software', required=True)
    parser.add_argument('--seed', type=int, required=True)
    parser.add_argument('--out', required=True)
    arguments = parser.parse_args()
    rclpy.init()
    try:
        return replay(arguments)
    finally:
        rclpy.try_shutdown()


# --- the test --------------------------------------------------------------------------------

def drive(tmp_path: Path, recording: Path, software: str) -> dict[str, np.ndarray]:
    # Imported here: run as the driver script, this file has no `support` on its path.
    from support.ros_processes import in_loopback_namespace, ros_environment

    out = tmp_path / 'answers.npz'
    command = [sys.executable, str(Path(__file__).resolve()), '--recording', str(recording),
               '--robots', str(ROBOTS), '--software', software, '--seed', str(SEED),
               '--out', str(out)]
    environment = ros_environment()
    result = subprocess.run(['timeout', '-k', '5', '300', *in_loopback_namespace(command)],
                            env=environment, capture_output=True, text=True)
    logs = '\n'.join(path.read_text() for path in sorted(tmp_path.glob('controller-*.log')))
    assert result.returncode == 0, result.stdout + result.stderr + logs
    return dict(np.load(out))


pytestmark = [pytest.mark.graph, pytest.mark.slow]


@pytest.mark.parametrize('software, wrong', [(MAPLE, CHOCOLATE), (CHOCOLATE, MAPLE),
                                             (EVOSTICK, CHOCOLATE)],
                         ids=['maple', 'chocolate', 'evostick'])
def test_the_node_answers_recorded_readings_with_the_cores_commands(tmp_path, software, wrong):
    recording = tmp_path / 'episode.mcap'
    closed_loop = record_episode(recording, small_mission(tmp_path), software)
    sequence = recorded_readings(recording)
    assert len(sequence) == STEPS and any(r.rab_received.any() for r in sequence)
    linear, angular = core_commands(software, sequence)
    # The recording's readings decode to what the closed loop answered (no drift on file).
    assert linear.tobytes() == np.array([c.linear_m_s[0] for c in closed_loop]).tobytes()

    answers = drive(tmp_path, recording, software)
    assert answers['steps'].tolist() == list(range(STEPS))
    assert answers['linear'].tobytes() == linear.tobytes()
    assert answers['angular'].tobytes() == angular.tobytes()
    assert answers['frames'].tolist() == [[topics.robot_frame(r) for r in range(ROBOTS)]] * STEPS
    assert int(answers['extra']) == 0  # one answer per robot and step, no more
    assert answers['exit_codes'].tolist() == [0] * len(HOSTS)
    # The check can fail: the commands vary, and other software answers otherwise.
    assert len(np.unique(answers['linear'])) > 3 and np.count_nonzero(answers['angular']) > 3
    wrong_linear, wrong_angular = core_commands(wrong, sequence)
    assert (wrong_linear.tobytes() != answers['linear'].tobytes()
            or wrong_angular.tobytes() != answers['angular'].tobytes())


if __name__ == '__main__':
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    sys.exit(main())
