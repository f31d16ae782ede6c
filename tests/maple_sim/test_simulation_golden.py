"""BatchSimulation against a golden file: every optimisation keeps every result bit.

`golden_simulation.json` holds, for each episode and each of 301 steps, the sha256 of the
readings' bytes and of the poses' bytes that `BatchSimulation` produced when the file was
made. Regenerate it only when a result is meant to change (a bug fix), and say so:
`ros2_ws/enter python tests/maple_sim/test_simulation_golden.py --regenerate`.
"""

from __future__ import annotations

import hashlib
import json
import pathlib
import sys

import numpy as np
import pytest

from maple_controller.randomness import Stream, uniform
from maple_controller.reference_model import (
    MAX_WHEEL_SPEED_M_S,
    READINGS_FIELDS,
    SensorReadings,
    WheelCommand,
)
from maple_sim.arena.mission import load_mission
from maple_sim.poses import RobotPoses
from maple_sim.simulation import BatchSimulation

GOLDEN_PATH = pathlib.Path(__file__).with_name('golden_simulation.json')
EPISODES = (('foraging', 1), ('foraging', 2), ('foraging', 3), ('aggregation', 4))
STEPS = 300
COMMAND_HOLD_STEPS = 7  # a robot keeps a drawn command this long, so it travels and collides


def varied_command(seeds, step, num_robots=20):
    """Return a (B, N) command drawn from keyed randomness, held for a few steps."""
    seed = np.asarray(seeds, dtype=np.uint64)[:, None, None]
    robot = np.arange(num_robots)[None, :, None]
    wheel = np.arange(2)[None, None, :]
    draw = uniform(seed, Stream.EVOLUTION, robot, step // COMMAND_HOLD_STEPS, wheel)
    return WheelCommand.from_wheel_speeds(MAX_WHEEL_SPEED_M_S * (2.0 * draw - 1.0))


def digest(*arrays):
    """Return the sha256 of the arrays' bytes, in order."""
    hasher = hashlib.sha256()
    for array in arrays:
        hasher.update(np.ascontiguousarray(array).tobytes())
    return hasher.hexdigest()


def episode_digests(readings: SensorReadings, poses: RobotPoses, b: int):
    """Return the (readings, poses) digests of episode b."""
    return (digest(*(getattr(readings, field)[b] for field in READINGS_FIELDS)),
            digest(poses.position_m[b], poses.yaw_rad[b]))


def trace(episodes, steps=STEPS):
    """Return per episode the list of (readings, poses) digests of steps 0..steps."""
    missions = [load_mission(name) for name, _ in episodes]
    seeds = [seed for _, seed in episodes]
    simulation = BatchSimulation()
    readings = simulation.reset(missions, seeds)
    digests = [[episode_digests(readings, simulation.poses(), b)] for b in range(len(seeds))]
    for step in range(steps):
        readings = simulation.step(varied_command(seeds, step))
        for b, episode in enumerate(digests):
            episode.append(episode_digests(readings, simulation.poses(), b))
    return digests


def golden():
    """Return the stored digests, keyed 'mission/seed'."""
    return json.loads(GOLDEN_PATH.read_text())['episodes']


def key(name, seed):
    return f'{name}/{seed}'


def assert_matches(episodes, digests, stored):
    for (name, seed), episode in zip(episodes, digests, strict=True):
        expected = stored[key(name, seed)]
        for step, (got, want) in enumerate(zip(episode, expected, strict=True)):
            assert list(got) == want, f'{key(name, seed)} diverged at step {step}'


def test_a_mixed_batch_reproduces_the_golden_readings_and_poses_bit_for_bit():
    assert_matches(EPISODES, trace(EPISODES), golden())


@pytest.mark.parametrize('episode', EPISODES[::3])
def test_an_episode_alone_reproduces_its_golden_readings_and_poses(episode):
    assert_matches([episode], trace([episode]), golden())


def regenerate():
    """Write the golden file from the current implementation."""
    digests = trace(EPISODES)
    document = {'steps': STEPS, 'command_hold_steps': COMMAND_HOLD_STEPS,
                'episodes': {key(name, seed): episode
                             for (name, seed), episode in zip(EPISODES, digests, strict=True)}}
    GOLDEN_PATH.write_text(json.dumps(document, indent=0) + '\n')


if __name__ == '__main__':
    if sys.argv[1:] != ['--regenerate']:
        raise SystemExit('usage: test_simulation_golden.py --regenerate')
    regenerate()
