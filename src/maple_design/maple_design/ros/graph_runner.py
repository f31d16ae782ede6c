"""Graph episodes: the deployment mirror, as real ROS 2 processes talking DDS.

Per episode: the tracker, the controllers (by default all robots hosted in one process), an
optional recorder and live view, and the simulator in lockstep, all on a ROS_DOMAIN_ID no
other graph on this machine holds, with DDS discovery kept on this host. The final score is
read from /tracking/score. Every process is started to die with the launcher (parent-death
signal) and is stopped when the episode ends, fails, or is interrupted. A process that dies
mid-episode ends it at once, with an error naming the process and the robots it hosted; the
recorder is stopped with SIGINT, so it finishes the recording of the episode up to that
moment.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
import contextlib
import ctypes
import fcntl
import functools
import os
from pathlib import Path
import shutil
import signal
import subprocess
import tempfile
import time

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from maple_controller.ros import topics
from maple_design.episodes.missions import cached_mission
from maple_design.episodes.spec import EpisodeResult, EpisodeSpec
from maple_design.ros.dds_scope import host_only_environment
from maple_sim.physics.chipmunk import REFERENCE_CHIPMUNK

DOMAIN_IDS = range(1, 101)
"""Domain ids graph episodes may take (ROS_DOMAIN_ID 0 is left to the user's own graph)."""
_PR_SET_PDEATHSIG = 1
STOP_GRACE_S = 5.0
STARTUP_TIMEOUT_S = 60.0
STEP_TIMEOUT_S = 15.0
"""The simulator's longest wait for one step's commands in a graph episode. A step takes
milliseconds, but two graphs on a loaded 2-core machine can stall a process for seconds; a
controller process that dies is noticed at once by the launcher, whatever this says."""
FINAL_SCORES_S = 5.0
"""The launcher's longest wait, once the tracker has exited, to take the scores it sent last
(the tracker exits once its readers have acknowledged them, so they are already here)."""


class GraphError(RuntimeError):
    """A graph episode that failed: a process died, timed out or never started. Names it."""


@contextlib.contextmanager
def free_domain_id() -> Iterator[int]:
    """Hold a ROS_DOMAIN_ID no other graph episode on this machine holds (a lock file each)."""
    folder = Path(tempfile.gettempdir()) / 'maple-domains'
    folder.mkdir(exist_ok=True)
    for domain in DOMAIN_IDS:
        with open(folder / f'{domain}.lock', 'w') as lock:
            try:
                fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                continue
            yield domain
            return
    raise GraphError(f'every ROS_DOMAIN_ID in {DOMAIN_IDS} is taken by another graph episode')


def _die_with_parent(parent: int) -> None:
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    if os.getppid() != parent:  # the launcher died before the signal was armed
        os._exit(1)


def exit_description(code: int) -> str:
    """Describe a process's exit status: 'exited with status 1' or 'was killed by SIGKILL'."""
    if code >= 0:
        return f'exited with status {code}'
    try:
        return f'was killed by {signal.Signals(-code).name}'
    except ValueError:
        return f'was killed by signal {-code}'


def robots_label(robots: range) -> str:
    """Name the robots a process hosts: 'robot 3 (epuck_03)' or 'robots 0-9 (epuck_00..09)'."""
    first, last = topics.robot_namespace(robots[0])[1:], topics.robot_namespace(robots[-1])[1:]
    if len(robots) == 1:
        return f'robot {robots[0]} ({first})'
    return f'robots {robots[0]}-{robots[-1]} ({first}..{last})'


class GraphProcesses:
    """The processes of one graph episode, each named, all stopped on `stop()`."""

    def __init__(self, domain_id: int, log_dir: Path, host_only: bool = True) -> None:
        """Prepare an environment on `domain_id`; process logs go to `log_dir`.

        With `host_only` (a graph episode) DDS stays on this host; without (a lab trial,
        whose robots are on the network) the processes get this process's DDS settings.
        """
        ros2 = shutil.which('ros2')
        if ros2 is None:
            raise GraphError('no ros2 command on PATH: run inside the environment '
                             '(ros2_ws/enter)')
        self._ros2, self.log_dir = ros2, log_dir
        base = host_only_environment(os.environ) if host_only else dict(os.environ)
        self.env = {**base, 'ROS_DOMAIN_ID': str(domain_id),
                    'RCUTILS_LOGGING_BUFFERED_STREAM': '0'}
        self.processes: dict[str, subprocess.Popen] = {}
        self.hosted: dict[str, range] = {}
        self.persistent: set[str] = set()

    def start(self, name: str, package: str, executable: str, **parameters: object) -> None:
        """Start `ros2 run package executable` with `parameters` as ROS parameters.

        A process named in `persistent` must run until stopped; its ending is a failure.
        """
        arguments = [f'{key}:={value}' for key, value in parameters.items()]
        command = [self._ros2, 'run', package, executable, '--ros-args']
        for argument in arguments:
            command += ['-p', argument]
        log = open(self.log_dir / f'{name}.log', 'w')  # noqa: SIM115 - closed with the process
        self.processes[name] = subprocess.Popen(
            command, env=self.env, stdout=log, stderr=subprocess.STDOUT,
            preexec_fn=functools.partial(_die_with_parent, os.getpid()))
        log.close()

    def failed(self) -> str | None:
        """Return the first process that failed (error, signal, early end) as a message, or None.

        A controller process is named with the robots it hosted.
        """
        for name, process in self.processes.items():
            code = process.poll()
            if code is None or (code == 0 and name not in self.persistent):
                continue
            label = name if name not in self.hosted else (
                f'the controller process of {robots_label(self.hosted[name])}')
            tail = (self.log_dir / f'{name}.log').read_text(errors='replace').strip()
            detail = ' | '.join(tail.splitlines()[-3:]) if code > 0 else 'no output after that'
            return f'{label} {exit_description(code)} mid-episode: {detail}'
        return None

    def stop(self) -> None:
        """Stop every process: SIGINT, then SIGKILL after a grace period."""
        for process in self.processes.values():
            if process.poll() is None:
                process.send_signal(signal.SIGINT)
        deadline = time.monotonic() + STOP_GRACE_S
        for process in self.processes.values():
            try:
                process.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


def start_graph(graph: GraphProcesses, spec: EpisodeSpec, robots_per_process: int,
                record: Path | None, listener: ScoreListener,
                live_view_port: int | None = None) -> None:
    """Start the tracker, the controllers, the recorder and live view (if any), the simulator.

    The live view only listens, so the episode runs the same with it; it is persistent, so a
    live view that cannot serve (its port taken) ends the episode with its own message.
    """
    mission = cached_mission(spec.mission)
    recorders = int(record is not None)
    graph.start('tracker', 'maple_tracking', 'tracker', mission=spec.mission,  # heard by us,
                exit_when_done='true', listeners=2 + recorders)  # the simulator, the recorders
    listener.wait_for_tracker(graph, STARTUP_TIMEOUT_S)
    for first in range(0, mission.num_robots, robots_per_process):
        count = min(robots_per_process, mission.num_robots - first)
        name = f'controllers {first}-{first + count - 1}'
        graph.hosted[name] = range(first, first + count)
        graph.persistent.add(name)
        graph.start(name, 'maple_controller', 'controller',
                    robot=first, count=count, robots=mission.num_robots,
                    software=f'"{spec.software}"', profile=spec.profile, seed=spec.seed,
                    listeners=1 + recorders)
    if record is not None:
        graph.persistent.add('recorder')
        graph.start('recorder', 'maple_design', 'recorder', output=record,
                    robots=mission.num_robots, use_sim_time='true', mission=f'"{spec.mission}"',
                    seed=spec.seed, software=f'"{spec.software}"', profile=spec.profile)
    if live_view_port is not None:
        graph.persistent.add('live_view')
        graph.start('live_view', 'maple_design', 'live_view', port=live_view_port)
    graph.start('simulator', 'maple_sim', 'simulator', mission=spec.mission, seed=spec.seed,
                substeps=spec.substeps, wait_for_tracker='true',
                recorders=recorders,
                step_timeout_s=STEP_TIMEOUT_S, exit_when_done='true')


class ScoreListener:
    """The launcher's ear on /tracking/score, matched to the tracker before the episode starts.

    It subscribes before anything runs and the simulator is started only once it hears the
    tracker, so even a fast episode on a loaded machine cannot end unheard.

    Attributes:
        node: the launcher's node, on which a caller may subscribe to more topics.
        executor: the executor spinning `node`; whatever spins it also takes the scores.
        scores: every score heard so far, in order.
    """

    def __init__(self, domain_id: int, duration_steps: int, rclpy_signals: bool = True) -> None:
        """Join `domain_id` and subscribe to /tracking/score, keeping every step's score.

        Without `rclpy_signals`, rclpy leaves Ctrl-C to Python (a KeyboardInterrupt) instead
        of shutting the context down, so the caller can still publish on its way out.
        """
        self._context = Context()
        rclpy.init(context=self._context, domain_id=domain_id,
                   signal_handler_options=None if rclpy_signals else SignalHandlerOptions.NO)
        self.node = rclpy.create_node('graph_launcher', context=self._context)
        self.scores: list[float] = []
        self._expected = duration_steps + 1  # the score before any step, then one per step
        self._subscription = self.node.create_subscription(
            topics.TRACKING_SCORE.msg_type, topics.TRACKING_SCORE.name,
            lambda msg: self.scores.append(msg.data),
            topics.TRACKING_SCORE.qos_for_whole_episode(duration_steps))
        self.executor = SingleThreadedExecutor(context=self._context)
        self.executor.add_node(self.node)

    def _spin_until(self, graph: GraphProcesses, done: Callable[[], bool], deadline: float,
                    what: str) -> None:
        while not done():
            problem = graph.failed()
            if problem is not None:
                raise GraphError(problem)
            if time.monotonic() > deadline:
                raise GraphError(what)
            self.executor.spin_once(timeout_sec=0.05)

    def wait_for_tracker(self, graph: GraphProcesses, timeout_s: float) -> None:
        """Return once the tracker's score publisher is matched."""
        self._spin_until(graph, lambda: self._subscription.get_publisher_count() > 0,
                         time.monotonic() + timeout_s,
                         f'the tracker did not come up within {timeout_s:.0f} s')

    def final_score(self, graph: GraphProcesses, timeout_s: float) -> float:
        """Listen until the tracker is done; return its last score.

        Raises:
            GraphError: also when the tracker scored fewer steps than the episode has (the
                poses of some steps never reached it): its final score would be wrong.
        """
        tracker = graph.processes['tracker']
        self._spin_until(graph, lambda: tracker.poll() is not None,
                         time.monotonic() + timeout_s,
                         f'the episode did not finish within {timeout_s:.0f} s')
        deadline = time.monotonic() + FINAL_SCORES_S  # acknowledged: already on this host
        while len(self.scores) < self._expected and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)
        problem = graph.failed()
        if problem is not None or not self.scores:
            raise GraphError(problem or 'the tracker ended without publishing a score')
        if len(self.scores) != self._expected:
            raise GraphError(f'the tracker published {len(self.scores) - 1} step scores where '
                             f'the episode has {self._expected - 1}: the poses of some steps '
                             "never reached it, so its final score is not the episode's")
        return self.scores[-1]

    def close(self) -> None:
        """Leave the domain."""
        rclpy.try_shutdown(context=self._context)


def run_graph_episode(spec: EpisodeSpec, robots_per_process: int | None = None,
                      record: Path | None = None, timeout_s: float = 600.0,
                      log_dir: Path | None = None,
                      live_view_port: int | None = None) -> EpisodeResult:
    """Run one episode as a ROS 2 graph and return its score (the batch path's, bit for bit).

    With `live_view_port`, the graph serves its live view on ws://127.0.0.1:<port>.

    Raises:
        GraphError: naming the process that failed, or the timeout.
        ValueError: on Chipmunk settings other than the reference's (the simulator node
            plays only those).
    """
    if spec.chipmunk != REFERENCE_CHIPMUNK:
        raise ValueError(f'a graph episode plays the reference Chipmunk settings only, got '
                         f'chipmunk={spec.chipmunk.label()}; run it through the batch path')
    mission = cached_mission(spec.mission)
    per_process = robots_per_process or mission.num_robots
    with free_domain_id() as domain_id, tempfile.TemporaryDirectory() as scratch:
        folder = Path(log_dir) if log_dir is not None else Path(scratch)
        folder.mkdir(parents=True, exist_ok=True)
        graph = GraphProcesses(domain_id, folder)
        listener = ScoreListener(domain_id, mission.duration_steps)
        try:
            start_graph(graph, spec, per_process, record, listener, live_view_port)
            score = listener.final_score(graph, timeout_s)
        finally:
            listener.close()
            graph.stop()
    return EpisodeResult(spec, score)
