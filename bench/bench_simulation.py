"""Benchmark BatchSimulation: episodes/s at B = 1, 8, 32, 64, against the previous implementation.

Run: `ros2_ws/enter python bench/bench_simulation.py [--steps 1200] [--mission foraging]
[--baseline-rev 80509b7] [--batch-sizes 1,8,32,64] [--substeps 10]`.

Every robot drives straight ahead (a fixed, trivial command), so the swarm piles up against
the walls as the episode goes on (the costliest case for the physics). Times are the CPU time
of the process (`time.process_time`), so the figures are episodes per second per core and
are disturbed less by other work on the machine. Measured side by side in one run, one batch
size after the other:

1. `BatchSimulation` end to end (reset + steps);
2. the previous implementation (`maple_sim` as of `--baseline-rev`, extracted with
   `git archive` into a temporary folder and run in a child process) on the same episodes;
   its final poses must equal ours bit for bit (at the reference's 10 sub-steps only, the
   previous implementation's fixed count; with `--substeps` another count, this run is
   skipped);
3. the same episodes again, sensed as `BatchSimulation` senses them but stepped as a plain
   pymunk program steps (velocities set and bodies read through pymunk's attributes, each
   sub-step a `Space.step`), timing the sensing and the bare pymunk stepping (the limit
   pymunk sets; issues 3 and 23). Its final poses are checked equal to those of run 1.
   "rest" is run 1's time less both: the wheel noise, the velocity write and the read.

`BatchSimulation` writes, steps and reads all its spaces in one compiled call that makes
the C calls pymunk's setters, `Space.step` and getters make (`maple_sim.physics.native`),
without their Python wrappers; so the script also prints, for twin episodes stepped side by side,
what one episode's control step costs both ways.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

from maple_controller.reference_model import CONTROL_PERIOD_S, MAX_WHEEL_SPEED_M_S, WheelCommand
from maple_sim.arena.mission import load_mission, Mission
from maple_sim.physics.epuck import body_velocity
from maple_sim.physics.space import DEFAULT_SUBSTEPS, EpisodeSpace
from maple_sim.placement import initial_poses
from maple_sim.poses import RobotPoses
from maple_sim.sensors.noise import seed_array
from maple_sim.sensors.suite import BatchSensing
from maple_sim.simulation import BatchSimulation

BATCH_SIZES = (1, 8, 32, 64)
BASELINE_REV = '80509b7'  # the commit before this optimisation
RECORDED_BASELINE = {1: 0.55, 8: 1.45}  # episodes/s, bench of BASELINE_REV as first measured

_CHILD = """
import hashlib, json, sys, time
sys.path.insert(0, sys.argv[1])
import numpy as np
import maple_sim
assert maple_sim.__path__[0].startswith(sys.argv[1]), maple_sim.__path__
from maple_controller.reference_model import WheelCommand
from maple_sim.arena.mission import load_mission
from maple_sim.simulation import BatchSimulation
mission, steps, batch = load_mission(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
command = WheelCommand.from_wheel_speeds(np.full((batch, mission.num_robots, 2), 0.12))
start = time.process_time()
simulation = BatchSimulation()
simulation.reset(mission, list(range(1, batch + 1)))
for _ in range(steps):
    simulation.step(command)
seconds = time.process_time() - start
poses = simulation.poses()
digest = hashlib.sha256(poses.position_m.tobytes() + poses.yaw_rad.tobytes()).hexdigest()
print(json.dumps({'seconds': seconds, 'poses': digest}))
"""


def straight_ahead(num_episodes: int, num_robots: int) -> WheelCommand:
    """Return the (B, N) command driving every robot straight at full speed."""
    return WheelCommand.from_wheel_speeds(
        np.full((num_episodes, num_robots, 2), MAX_WHEEL_SPEED_M_S))


def poses_digest(poses: RobotPoses) -> str:
    """Return the sha256 of the poses' bytes."""
    return hashlib.sha256(poses.position_m.tobytes() + poses.yaw_rad.tobytes()).hexdigest()


def run_batch(mission: Mission, seeds: list[int], steps: int, substeps: int
              ) -> tuple[float, RobotPoses]:
    """Return the CPU time of a whole batch through BatchSimulation, and its final poses."""
    command = straight_ahead(len(seeds), mission.num_robots)
    start = time.process_time()
    simulation = BatchSimulation(substeps)
    simulation.reset(mission, seeds)
    for _ in range(steps):
        simulation.step(command)
    return time.process_time() - start, simulation.poses()


def run_phases(mission: Mission, seeds: list[int], steps: int, substeps: int
               ) -> tuple[dict[str, float], RobotPoses]:
    """Return the sensing and bare-stepping CPU times of the batch, stepped as plain pymunk.

    The same episodes as `run_batch`, sensed as `BatchSimulation` senses them, but with the
    physics of a plain pymunk program: each control body's velocity set through its
    attributes, a `Space.step` per sub-step (the time counted as pymunk's) and each body read
    through its attributes (neither counted). Its final poses must equal `run_batch`'s.
    """
    checked = seed_array(seeds)
    placed = initial_poses(mission, checked)
    episodes = [EpisodeSpace(mission.arena, placed.position_m[b], placed.yaw_rad[b], substeps)
                for b in range(len(seeds))]
    sensing = BatchSensing((mission,) * len(seeds), checked, mission.num_robots)
    command = straight_ahead(len(seeds), mission.num_robots)
    times = {'sensing': 0.0, 'pymunk': 0.0}
    position, yaw = plain_poses(episodes)
    for step in range(steps + 1):
        if step > 0:
            speeds = command.wheel_speeds() * sensing.keys.wheel_factors(step - 1)
            set_velocities(episodes, *body_velocity(speeds, yaw))
            times['pymunk'] += bare_stepping(episodes)
            position, yaw = plain_poses(episodes)
        start = time.process_time()
        sensing.sense(position, yaw, step)
        times['sensing'] += time.process_time() - start
    return times, RobotPoses(position_m=position, yaw_rad=yaw)


def set_velocities(episodes: list[EpisodeSpace], linear: np.ndarray, angular: np.ndarray
                   ) -> None:
    """Set every control body's velocities through pymunk's attributes, (B, N, 2) and (B, N)."""
    for episode, velocities, turns in zip(episodes, linear.tolist(), angular.tolist(),
                                          strict=True):
        for (_, control), velocity, turn in zip(episode.robots, velocities, turns,
                                                strict=True):
            control.velocity, control.angular_velocity = velocity, turn


def bare_stepping(episodes: list[EpisodeSpace]) -> float:
    """Step every episode's sub-steps, each a `Space.step`; return the CPU seconds it took.

    That is how a plain pymunk program steps.
    """
    start = time.process_time()
    for episode in episodes:
        dt = CONTROL_PERIOD_S / episode.substeps
        for _ in range(episode.substeps):
            episode.space.step(dt)
    return time.process_time() - start


def plain_poses(episodes: list[EpisodeSpace]) -> tuple[np.ndarray, np.ndarray]:
    """Read every e-puck through pymunk's attributes: (B, N, 2) centres, (B, N) yaws."""
    position = np.array([[tuple(body.position) for body, _ in episode.robots]
                         for episode in episodes])
    angle = np.array([[body.angle for body, _ in episode.robots] for episode in episodes])
    return position, np.remainder(angle + np.pi, 2.0 * np.pi) - np.pi


def wrapper_cost(mission: Mission, steps: int, substeps: int) -> tuple[float, float]:
    """Return the CPU microseconds of one episode's control step, plain pymunk and ours.

    Plain: the velocities set and the poses read through pymunk's attributes around a
    `Space.step` per sub-step; ours: `EpisodeSpace.drive` (`physics.native`). Twin episodes
    are stepped side by side; their poses must stay equal.
    """
    placed = initial_poses(mission, seed_array([1]))
    twins = [EpisodeSpace(mission.arena, placed.position_m[0], placed.yaw_rad[0], substeps)
             for _ in range(2)]
    speeds = straight_ahead(1, mission.num_robots).wheel_speeds()
    seconds = [0.0, 0.0]
    _, yaw = plain_poses(twins[:1])
    for _ in range(steps):
        start = time.process_time()
        set_velocities(twins[:1], *body_velocity(speeds, yaw))
        bare_stepping(twins[:1])
        _, yaw = plain_poses(twins[:1])
        seconds[0] += time.process_time() - start
        velocity = body_velocity(speeds[0], twins[1].pose_arrays()[1])
        start = time.process_time()
        twins[1].drive(*velocity)
        seconds[1] += time.process_time() - start
    if plain_poses(twins[:1])[0][0].tobytes() != twins[1].poses()[0].tobytes():
        raise SystemExit('EpisodeSpace.drive ended elsewhere than a plain pymunk program')
    return 1e6 * seconds[0] / steps, 1e6 * seconds[1] / steps


def run_baseline(revision: str, mission: str, steps: int, num_episodes: int
                 ) -> dict[str, object] | None:
    """Return the previous implementation's time and final poses digest, or None if unavailable."""
    root = pathlib.Path(__file__).resolve().parents[1]
    with tempfile.TemporaryDirectory() as folder:
        archive = subprocess.run(['git', '-C', str(root), 'archive', revision,
                                  'src/maple_sim/maple_sim'], capture_output=True)
        if archive.returncode != 0:
            return None
        subprocess.run(['tar', '-x', '-C', folder], input=archive.stdout, check=True)
        child = subprocess.run(
            [sys.executable, '-c', _CHILD, f'{folder}/src/maple_sim', mission, str(steps),
             str(num_episodes)], capture_output=True, text=True, check=True)
    return json.loads(child.stdout.strip().splitlines()[-1])


def main() -> None:
    """Print the side-by-side table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--steps', type=int, default=1200)
    parser.add_argument('--mission', default='foraging')
    parser.add_argument('--baseline-rev', default=BASELINE_REV)
    parser.add_argument('--batch-sizes', default=','.join(map(str, BATCH_SIZES)),
                        type=lambda text: [int(size) for size in text.split(',')])
    parser.add_argument('--substeps', type=int, default=DEFAULT_SUBSTEPS)
    args = parser.parse_args()
    if args.substeps < 1:
        parser.error(f'--substeps must be at least 1, got {args.substeps}')
    mission = load_mission(args.mission)
    print(f'mission {mission.name}, {mission.num_robots} robots, {args.steps} steps, '
          f'{args.substeps} physics sub-steps, every robot straight ahead, CPU time; previous = '
          f'maple_sim at {args.baseline_rev}')
    print(f'{"B":>3} {"ep/s":>7} {"prev ep/s":>10} {"speed-up":>9} {"s/ep":>7} '
          f'{"sensing s/ep":>13} {"pymunk s/ep":>12} {"rest s/ep":>10} {"beyond pymunk":>14}')
    for num_episodes in args.batch_sizes:
        _print_row(mission, args, num_episodes)
    plain, ours = wrapper_cost(mission, args.steps, args.substeps)
    print(f"one episode's control step ({args.substeps} sub-steps, velocity write and "
          f'read): {plain:.1f} us as a plain pymunk program (attributes, a Space.step per '
          f'sub-step), {ours:.1f} us through EpisodeSpace.drive (compiled, physics.native)')


def _print_row(mission: Mission, args: argparse.Namespace, num_episodes: int) -> None:
    seeds = list(range(1, num_episodes + 1))
    total, final = run_batch(mission, seeds, args.steps, args.substeps)
    times, mirrored = run_phases(mission, seeds, args.steps, args.substeps)
    if not final.identical_to(mirrored):
        raise SystemExit('the phase-by-phase run diverged from BatchSimulation')
    previous, speed_up = _previous(mission, args, num_episodes, final, total)
    per_episode = {phase: seconds / num_episodes for phase, seconds in times.items()}
    beyond = (total / num_episodes - per_episode['pymunk']) / per_episode['pymunk']
    rest = total / num_episodes - per_episode['pymunk'] - per_episode['sensing']
    print(f'{num_episodes:>3} {num_episodes / total:>7.3f} {previous} {speed_up:>9} '
          f'{total / num_episodes:>7.3f} {per_episode["sensing"]:>13.3f} '
          f'{per_episode["pymunk"]:>12.3f} {rest:>10.3f} {100.0 * beyond:>13.0f}%')



def _previous(mission: Mission, args: argparse.Namespace, num_episodes: int,
              final: RobotPoses, total: float) -> tuple[str, str]:
    """Return the previous implementation's episodes/s and our speed-up, as table cells.

    The previous implementation has the reference's 10 sub-steps built in, so at any other
    count there is nothing to compare with and both cells are '-'.
    """
    if args.substeps != DEFAULT_SUBSTEPS:
        return f'{"-":>10}', '-'
    baseline = run_baseline(args.baseline_rev, mission.name, args.steps, num_episodes)
    if baseline is None:
        rate = RECORDED_BASELINE.get(num_episodes, float('nan'))
        return f'{rate:>9.2f}*', f'{num_episodes / total / rate:.2f}x'
    if baseline['poses'] != poses_digest(final):
        raise SystemExit(f'B={num_episodes}: the previous implementation ended elsewhere')
    rate = num_episodes / float(baseline['seconds'])
    return f'{rate:>10.3f}', f'{num_episodes / total / rate:.2f}x'


if __name__ == '__main__':
    main()
