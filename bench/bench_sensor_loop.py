"""Benchmark the vectorised sensor suite against a plain per-robot Python loop (issue 3).

Run: `ros2_ws/enter python bench/bench_sensor_loop.py [--mission foraging] [--calls 40]
[--episodes 32] [--snapshot-steps 0 30 100 300] [--batch-sizes 1 8 32]`.

The baseline is the test-only oracle `oracles.sensors` (tests/oracles/sensors.py): the four
RM1.1 sensors written robot by robot, ray by ray, peer by peer in Python floats, with the
suite's keyed noise and loss draws. The poses
are real: a `BatchSimulation` of `--episodes` episodes (seeds 1, 2, ...) in which every robot
drives straight ahead at full speed, so that the swarms reach the walls and pile up against
them and each other; its poses are taken after each of `--snapshot-steps`.

1. Coverage: on each snapshot, how many proximity rays meet a wall or a robot, how many
   robots have the light hidden by a robot or a wall, how many robot pairs are within
   0.7 m and how many of those have a third robot in between, and how many messages arrive.
   (No wall ever hides the foraging light, 0.75 m above a point 2.4 cm behind the south
   wall's face, from a robot inside; tests/maple_sim/test_sensor_loop.py checks wall
   occlusion with a low light.)
2. Faithfulness: on each snapshot, `BatchSensing.sense` must give the simulation's own
   readings of that step, and the loop (`NUMPY_SCALARS`) must give them bit for bit; the
   loop on the `math` module (`MATH_MODULE`) must agree to 1e-9 with the same messages.
3. Speed: `--calls` sensing calls at each batch size of the first B episodes of the
   snapshots (cycling through them), timed call by call, interleaved (vectorised, loop,
   loop on `math`), in CPU time of this process (`time.process_time`), after one untimed
   call each. Printed: sensing calls/s, robot-senses/s (calls * B * N / s) and the ratio of
   the vectorised rate to each loop's.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass
import os
import time

import _oracle_path  # noqa: F401 (puts tests/ on the path for oracles)
import numpy as np
from numpy.typing import NDArray

from maple_controller.reference_model import (
    MAX_WHEEL_SPEED_M_S,
    RAB_MAX_RANGE_M,
    READINGS_FIELDS,
    SensorReadings,
    WheelCommand,
)
from maple_sim.arena.mission import load_mission, Mission
from maple_sim.sensors.noise import seed_array
from maple_sim.sensors.proximity import PROXIMITY_RANGE_M
from maple_sim.sensors.suite import BatchSensing
from maple_sim.simulation import BatchSimulation
from oracles.sensors import (
    light_blocker,
    line_of_sight,
    LoopSensing,
    MATH_MODULE,
    NUMPY_SCALARS,
    proximity_hits,
    sight_of,
    Swarm,
    swarm_of,
    World,
)

FloatArray = NDArray[np.float64]
Sense = Callable[[FloatArray, FloatArray, int], SensorReadings]
MATH_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Snapshot:
    """The poses of a batch after `step` control steps, and what the simulation sensed."""

    step: int
    position_m: FloatArray
    yaw_rad: FloatArray
    readings: SensorReadings


def swarm_snapshots(mission: Mission, seeds: NDArray[np.uint64], steps: list[int]
                    ) -> list[Snapshot]:
    """Return the poses and readings after each of `steps`, every robot driving straight."""
    simulation = BatchSimulation()
    readings = simulation.reset(mission, seeds)
    command = WheelCommand.from_wheel_speeds(
        np.full((len(seeds), mission.num_robots, 2), MAX_WHEEL_SPEED_M_S))
    snapshots = []
    for step in range(max(steps) + 1):
        if step > 0:
            readings = simulation.step(command)
        if step in steps:
            poses = simulation.poses()
            snapshots.append(Snapshot(step, poses.position_m.copy(), poses.yaw_rad.copy(),
                                      readings))
    return snapshots


# --- 1. coverage -------------------------------------------------------------------------------

def coverage(mission: Mission, snapshot: Snapshot) -> dict[str, int]:
    """Return how often each case the sensors handle occurs in the snapshot."""
    world = World.of(mission)
    counts = dict.fromkeys(('wall rays', 'robot rays', 'robot-hidden', 'wall-hidden',
                            'pairs < 0.7 m', 'pairs blocked'), 0)
    for b in range(snapshot.yaw_rad.shape[0]):
        swarm = swarm_of(snapshot.position_m[b], snapshot.yaw_rad[b])
        for robot in range(len(swarm.x)):
            _count_robot(world, swarm, robot, counts)
    counts['messages'] = int(snapshot.readings.rab_received.sum())
    return counts


def _count_robot(world: World, swarm: Swarm, robot: int, counts: dict[str, int]) -> None:
    """Add one robot's proximity hits, hidden lamps and pairs to `counts`."""
    for wall_m, peer_m in proximity_hits(world, swarm, robot):
        counts['wall rays'] += wall_m <= PROXIMITY_RANGE_M
        counts['robot rays'] += peer_m <= PROXIMITY_RANGE_M
    for lamp in world.lamps:
        blocker = light_blocker(world, swarm, robot, lamp,
                                sight_of(swarm, robot, lamp, NUMPY_SCALARS))
        if blocker is not None:
            counts[f'{blocker}-hidden'] += 1
    for peer in range(robot + 1, len(swarm.x)):
        if np.hypot(swarm.x[peer] - swarm.x[robot],
                    swarm.y[peer] - swarm.y[robot]) < RAB_MAX_RANGE_M:
            counts['pairs < 0.7 m'] += 1
            counts['pairs blocked'] += not line_of_sight(swarm, robot, peer, NUMPY_SCALARS)


# --- 2. faithfulness ---------------------------------------------------------------------------

def largest_difference(a: SensorReadings, b: SensorReadings) -> float:
    """Return the largest absolute difference of any reading field."""
    return max(float(np.abs(getattr(a, field).astype(np.float64)
                            - getattr(b, field).astype(np.float64)).max())
               for field in READINGS_FIELDS)


def check(mission: Mission, seeds: NDArray[np.uint64], snapshots: list[Snapshot]) -> None:
    """Print and enforce that the loop gives the suite's readings; exit on a difference."""
    missions = (mission,) * len(seeds)
    vectorised = BatchSensing(missions, seeds, mission.num_robots)
    exact = LoopSensing(missions, seeds, mission.num_robots, NUMPY_SCALARS)
    plain = LoopSensing(missions, seeds, mission.num_robots, MATH_MODULE)
    for snapshot in snapshots:
        poses = (snapshot.position_m, snapshot.yaw_rad, snapshot.step)
        suite = vectorised.sense(*poses)
        loop, on_math = exact.sense(*poses), plain.sense(*poses)
        difference = largest_difference(suite, on_math)
        same = suite.identical_to(snapshot.readings)
        print(f'step {snapshot.step:>4}: suite = simulation {same}'
              f', loop = suite bit for bit {loop.identical_to(suite)}, loop on math: largest '
              f'difference {difference:.1e}, same messages '
              f'{bool((on_math.rab_received == suite.rab_received).all())}')
        if not (same and loop.identical_to(suite)
                and difference <= MATH_TOLERANCE
                and (on_math.rab_received == suite.rab_received).all()):
            raise SystemExit('the loop and the suite disagree')


# --- 3. speed ----------------------------------------------------------------------------------

def time_calls(senses: dict[str, Sense], snapshots: list[Snapshot], num_episodes: int,
               calls: int) -> dict[str, float]:
    """Return each implementation's CPU seconds for `calls` sensing calls, interleaved."""
    seconds = dict.fromkeys(senses, 0.0)
    for call in range(-1, calls):  # call -1 warms up, untimed
        snapshot = snapshots[call % len(snapshots)]
        poses = (snapshot.position_m[:num_episodes], snapshot.yaw_rad[:num_episodes],
                 snapshot.step)
        for name, sense in senses.items():
            start = time.process_time()
            sense(*poses)
            if call >= 0:
                seconds[name] += time.process_time() - start
    return seconds


def speed_rows(mission: Mission, seeds: NDArray[np.uint64], snapshots: list[Snapshot],
               num_episodes: int, calls: int) -> None:
    """Print the speed rows of one batch size."""
    missions, chosen = (mission,) * num_episodes, seeds[:num_episodes]
    senses = {
        'vectorised': BatchSensing(missions, chosen, mission.num_robots).sense,
        'loop (numpy scalars)': LoopSensing(missions, chosen, mission.num_robots).sense,
        'loop (math module)': LoopSensing(missions, chosen, mission.num_robots,
                                          MATH_MODULE).sense,
    }
    seconds = time_calls(senses, snapshots, num_episodes, calls)
    robots = calls * num_episodes * mission.num_robots
    for name, total in seconds.items():
        ratio = seconds[name] / seconds['vectorised']
        print(f'{num_episodes:>3} {calls:>5} {name:<21} {calls / total:>9.1f} '
              f'{robots / total:>13.0f} {1e6 * total / robots:>11.1f} {ratio:>8.1f}x')


def main() -> None:
    """Print coverage, faithfulness and the speed table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--mission', default='foraging')
    parser.add_argument('--calls', type=int, default=40)
    parser.add_argument('--episodes', type=int, default=32)
    parser.add_argument('--snapshot-steps', type=int, nargs='+', default=[0, 30, 100, 300])
    parser.add_argument('--batch-sizes', type=int, nargs='+', default=[1, 8, 32])
    args = parser.parse_args()
    if max(args.batch_sizes) > args.episodes:
        raise SystemExit('--batch-sizes cannot exceed --episodes')
    mission = load_mission(args.mission)
    seeds = seed_array(list(range(1, args.episodes + 1)))
    snapshots = swarm_snapshots(mission, seeds, args.snapshot_steps)
    print(f'mission {mission.name}, {args.episodes} episodes x {mission.num_robots} robots, '
          'every robot straight ahead; load average '
          f'{" ".join(f"{load:.2f}" for load in os.getloadavg())}')
    for snapshot in snapshots:
        print(f'step {snapshot.step:>4}: ' + ', '.join(
            f'{name} {count}' for name, count in coverage(mission, snapshot).items()))
    check(mission, seeds, snapshots)
    print(f'{"B":>3} {"calls":>5} {"implementation":<21} {"calls/s":>9} {"robot-senses/s":>13} '
          f'{"us/robot":>11} {"vs suite":>9}')
    for num_episodes in args.batch_sizes:
        speed_rows(mission, seeds, snapshots, num_episodes, args.calls)
    print(f'load average {" ".join(f"{load:.2f}" for load in os.getloadavg())}')


if __name__ == '__main__':
    main()
