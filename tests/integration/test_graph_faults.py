"""Faults of graph episodes: a dead controller process, a killed launcher, two graphs at once.

A controller process killed mid-episode ends the episode within 5 s with an error naming the
robots it hosted, leaves no process behind and a recording of the episode up to that moment;
a launcher killed mid-episode takes every process of its graph with it; and two graph
episodes running at once (each on its own ROS_DOMAIN_ID) score and record as they do alone.
"""

from __future__ import annotations

from collections import Counter
import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import pytest

from maple_design.recording.episode_recording import read_tracking
from maple_design.recording.mcap_reading import read_recording
from support.design_runs import shortened_mission
from support.process_tree import alive, command_line, descendants
from support.repository import WORKSPACE
from support.ros_processes import in_loopback_namespace, ros_environment

pytestmark = [pytest.mark.graph, pytest.mark.slow]

ROS2 = str(WORKSPACE / 'bin' / 'ros2')
CHOCOLATE = ('--fsm-config --nstates 2 --s0 0 --rwm0 4 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.57 '
             '--s1 2 --n1 1 --n1x0 0 --c1x0 2 --p1x0 0.57')
STARTUP_TIMEOUT_S = 90.0
SCORE_LISTENER_DRIVER = Path(__file__).parents[1] / 'support' / 'score_listener_driver.py'


def episode_command(mission: Path, seed: int, record: Path, *extra: str) -> list[str]:
    return [ROS2, 'run', 'maple_design', 'episode', '--mission', str(mission), '--software',
            CHOCOLATE, '--seeds', str(seed), '--record', str(record), '--json', *extra]


def start_graph(command: list[str]) -> subprocess.Popen:
    """Start a launcher in a loopback namespace of its own; its pid is the launcher's."""
    return subprocess.Popen(in_loopback_namespace(command), env=ros_environment(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def wait_until_running(launcher: subprocess.Popen, record: Path) -> set[int]:
    """Wait until the episode has run a while; return the pid of every process of its graph.

    The recorder writes its file in compressed chunks of about 1 MB of messages (some 40
    steps of 20 robots): the file growing past its channel declarations means the episode
    is well under way.
    """
    deadline, declared = time.monotonic() + STARTUP_TIMEOUT_S, None
    while time.monotonic() < deadline and launcher.poll() is None:
        sizes = [path.stat().st_size for path in record.glob('*.mcap.partial')]
        if sizes and declared is None:
            declared = sizes[0]
        if sizes and declared is not None and sizes[0] > declared:
            return descendants(launcher.pid)
        time.sleep(0.05)
    pytest.fail(f'the graph never ran: {launcher.poll()} {launcher.stderr.read()[-2000:]}')


def survivors(pids: set[int], within_s: float) -> list[str]:
    deadline = time.monotonic() + within_s
    while time.monotonic() < deadline and any(alive(pid) for pid in pids):
        time.sleep(0.1)
    return [f'{pid}: {command_line(pid)}' for pid in pids if alive(pid)]


def clean_up(launcher: subprocess.Popen, pids: set[int]) -> None:
    """Leave nothing running whatever the test's outcome (the test checks before this)."""
    for pid in [launcher.pid, *pids]:
        if alive(pid):
            os.kill(pid, signal.SIGKILL)
    launcher.wait()


def batch_tracking(mission: Path, seed: int, folder: Path) -> object:
    result = subprocess.run(episode_command(mission, seed, folder), env=ros_environment(),
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-2000:]
    return json.loads(result.stdout), read_tracking(next(folder.glob('*.mcap')))


def test_a_killed_controller_process_ends_the_episode_naming_its_robots(tmp_path):
    mission = shortened_mission(tmp_path, 'aggregation', 60.0)
    launcher = start_graph(episode_command(mission, 5, tmp_path / 'graph',
                                           '--graph', '--robots-per-process', '10'))
    pids: set[int] = set()
    try:
        pids = wait_until_running(launcher, tmp_path / 'graph')
        victim = next(pid for pid in pids if 'maple_controller/controller' in command_line(pid)
                      and 'robot:=10 ' in command_line(pid))
        os.kill(victim, signal.SIGKILL)
        _, stderr = launcher.communicate(timeout=5.0)  # the episode ends within 5 s
        assert launcher.returncode == 2, stderr
        assert stderr.strip().count('\n') == 0, stderr
        assert 'robots 10-19' in stderr and 'SIGKILL' in stderr, stderr
        assert survivors(pids, within_s=0.5) == []
    finally:
        clean_up(launcher, pids)
    recording = read_recording(next((tmp_path / 'graph').glob('*.mcap*')))
    assert recording.problem is None  # the recorder was stopped with SIGINT: a finished file
    graph = read_tracking(recording)
    _, batch = batch_tracking(mission, 5, tmp_path / 'batch')
    steps = len(graph.steps)
    assert 10 < steps < len(batch.steps)
    assert graph.steps.tolist() == list(range(steps))
    assert graph.position_m.tobytes() == batch.position_m[:steps].tobytes()


def test_a_killed_launcher_takes_every_process_of_its_graph_with_it(tmp_path):
    mission = shortened_mission(tmp_path, 'aggregation', 60.0)
    launcher = start_graph(episode_command(mission, 5, tmp_path / 'graph', '--graph'))
    pids: set[int] = set()
    try:
        pids = wait_until_running(launcher, tmp_path / 'graph')
        # the ros2 stand-in running the episode launcher, whose children die with it
        assert 'ros2 run maple_design episode' in command_line(launcher.pid)
        assert len(pids) >= 4  # tracker, controllers, recorder, simulator
        os.kill(launcher.pid, signal.SIGKILL)
        launcher.wait(timeout=5.0)
        assert survivors(pids, within_s=10.0) == []  # parent-death signal: SIGTERM
    finally:
        clean_up(launcher, pids)
    recording = read_recording(next((tmp_path / 'graph').glob('*.mcap*')))
    assert recording.messages  # finished on SIGTERM, or readable as far as it got


def run_together(commands: list[list[str]], cwd: Path) -> subprocess.CompletedProcess:
    """Run the commands at once, as one shell's background jobs, in one loopback namespace."""
    jobs = [' '.join(f"'{word}'" for word in command) + f' > out{index}.json & p{index}=$!'
            for index, command in enumerate(commands)]
    waits = '; '.join(f'wait $p{index} || failed=1' for index in range(len(commands)))
    script = 'failed=0; ' + '; '.join(jobs) + f'; {waits}; exit $failed'  # any failure fails
    return subprocess.run(['timeout', '-k', '5', '300',
                           *in_loopback_namespace(['sh', '-c', script])],
                          cwd=cwd, env=ros_environment(), capture_output=True, text=True)


def test_two_graph_episodes_at_once_score_and_record_as_they_do_alone(tmp_path):
    episodes = [(shortened_mission(tmp_path, 'aggregation', 8.0), 5),
                (shortened_mission(tmp_path, 'foraging', 8.0), 6)]
    alone, together = [], []
    for index, (mission, seed) in enumerate(episodes):
        command = episode_command(mission, seed, tmp_path / f'alone{index}', '--graph')
        result = subprocess.run(['timeout', '-k', '5', '300', *in_loopback_namespace(command)],
                                env=ros_environment(), capture_output=True, text=True)
        assert result.returncode == 0, result.stderr[-2000:]
        alone.append(json.loads(result.stdout)['scores'])
    result = run_together([episode_command(mission, seed, tmp_path / f'together{index}',
                                           '--graph')
                           for index, (mission, seed) in enumerate(episodes)], tmp_path)
    assert result.returncode == 0, result.stderr[-2000:]
    for index in range(len(episodes)):
        together.append(json.loads((tmp_path / f'out{index}.json').read_text())['scores'])
        solo = read_recording(next((tmp_path / f'alone{index}').glob('*.mcap')))
        both = read_recording(next((tmp_path / f'together{index}').glob('*.mcap')))
        assert Counter(m.topic for m in both.messages) == Counter(m.topic for m in solo.messages)
        assert read_tracking(both).steps.tolist() == list(range(81))
        assert (read_tracking(both).position_m.tobytes()
                == read_tracking(solo).position_m.tobytes())
        assert read_tracking(both).scores[-1] == read_tracking(solo).scores[-1]
    assert together == alone


def listen_to_scores(scores: int, steps: int) -> dict:
    """What a launcher's score listener makes of a tracker that sent `scores` scores."""
    command = [sys.executable, str(SCORE_LISTENER_DRIVER), '--scores', str(scores),
               '--steps', str(steps)]
    result = subprocess.run(['timeout', '-k', '5', '60', *in_loopback_namespace(command)],
                            env=ros_environment(), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[-2000:]
    return json.loads(result.stdout.splitlines()[-1])


def test_the_launcher_takes_the_final_score_of_a_tracker_that_sent_every_step_at_once():
    # A tracker that fell behind sends its last scores in a burst before exiting.
    assert listen_to_scores(scores=1 + 150, steps=150) == {'score': 150.0}


def test_a_tracker_that_missed_steps_fails_the_graph_episode_rather_than_score_it():
    outcome = listen_to_scores(scores=1 + 140, steps=150)
    assert outcome == {'error': 'the tracker published 140 step scores where the episode has '
                                "150: the poses of some steps never reached it, so its final "
                                "score is not the episode's"}
