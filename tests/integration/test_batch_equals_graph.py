"""The central test: a graph episode (real processes, DDS) equals the batch episode, bit for bit.

For Maple, Chocolate and EvoStick software on two missions, `episode --graph` and the batch
`episode` give the same score, and their recordings hold the same poses and scores, logged on
simulated time.
"""

from __future__ import annotations

import json
from pathlib import Path
import subprocess

import numpy as np
import pytest

from maple_controller import randomness
from maple_controller.randomness import Stream
from maple_controller.ros import topics
from maple_design.recording.episode_recording import read_messages, read_tracking
from support.design_runs import shortened_mission
from support.repository import WORKSPACE
from support.ros_processes import in_loopback_namespace, ros_environment

pytestmark = [pytest.mark.graph, pytest.mark.slow]

ROS2 = str(WORKSPACE / 'bin' / 'ros2')
MAPLE = ('--bt-config --nroot 3 --nchildroot 2 --n0 0 --nchild0 2 --n00 6 --c00 1 --p00 0.8 '
         '--n01 5 --a01 0 --rwm01 20 --p01 0 --n1 0 --nchild1 2 --n10 6 --c10 5 --p10 0.3 '
         '--n11 5 --a11 4 --att11 3.5 --p11 0')
CHOCOLATE = ('--fsm-config --nstates 2 --s0 0 --rwm0 4 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.57 '
             '--s1 2 --n1 1 --n1x0 0 --c1x0 2 --p1x0 0.57')
WEIGHTS = 10 * randomness.uniform(7, Stream.EVOLUTION, 0, 0, np.arange(50)) - 5
EVOSTICK = ('--nn-config --ninputs 24 --noutputs 2 --weights '
            + ' '.join(f'{w:.4f}' for w in WEIGHTS))


def pose_log_lags_ns(recording: Path) -> list[int]:
    """Each recorded pose's stamp minus its log time (the recorder's simulated clock)."""
    stamps = [(record.payload['header']['stamp'], record.log_time_ns) for record in
              read_messages(recording, frozenset({topics.TRACKING_POSES.name}))]
    return [stamp['sec'] * 10**9 + stamp['nanosec'] - log_time_ns for stamp, log_time_ns in stamps]


def episode(mission: Path, software: str, record: Path, *extra: str) -> dict:
    command = [ROS2, 'run', 'maple_design', 'episode', '--mission', str(mission), '--software',
               software, '--seeds', '5', '--record', str(record), '--json', *extra]
    if '--graph' in extra:
        command = ['timeout', '-k', '5', '240', *in_loopback_namespace(command)]
    result = subprocess.run(command, env=ros_environment(), capture_output=True, text=True,
                            timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    return json.loads(result.stdout)


@pytest.mark.parametrize('software', [MAPLE, CHOCOLATE, EVOSTICK], ids=['maple', 'chocolate',
                                                                       'evostick'])
@pytest.mark.parametrize('mission_name', ['foraging', 'aggregation'])
def test_graph_and_batch_give_the_same_score_and_recorded_poses(tmp_path, software,
                                                                 mission_name):
    mission = shortened_mission(tmp_path, mission_name, 8.0)
    batch = episode(mission, software, tmp_path / 'batch')
    graph = episode(mission, software, tmp_path / 'graph', '--graph')
    assert graph['scores'] == batch['scores']
    name = f'{mission.stem}-seed5.mcap'
    batch_tracking = read_tracking(tmp_path / 'batch' / name)
    graph_tracking = read_tracking(tmp_path / 'graph' / name)
    assert graph_tracking.steps.tolist() == batch_tracking.steps.tolist() == list(range(81))
    assert graph_tracking.position_m.tobytes() == batch_tracking.position_m.tobytes()
    assert graph_tracking.scores[-1] == batch_tracking.scores[-1] == batch['scores'][0]
    assert set(pose_log_lags_ns(tmp_path / 'batch' / name)) == {0}
    assert all(0 <= lag <= 5 * 10**8 for lag in pose_log_lags_ns(tmp_path / 'graph' / name))
