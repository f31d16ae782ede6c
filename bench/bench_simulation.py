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
3. the same episodes again, stepped phase by phase as `BatchSimulation.step` does, timing
   the sensing, the physics, and within the physics the bare pymunk stepping (the limit
   pymunk sets; issue 3): each sub-step a `Space.step`, as a plain pymunk program steps.
   Its final poses are checked equal to those of run 1.

`BatchSimulation` itself runs the first sub-step of a control step through `Space.step` and
the others through Chipmunk's `cpSpaceStep` (`EpisodeSpace.advance`), which skips pymunk's
Python wrapper; part of its margin over bare stepping comes from there. So the script also
prints, for twin episodes stepped side by side, what a control step of sub-steps costs both
ways.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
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
from maple_sim.physics.batch import SpaceBatch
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
    """Return sensing, physics and bare-stepping CPU times of the batch, phase by phase."""
    checked = seed_array(seeds)
    placed = initial_poses(mission, checked)
    episodes = [EpisodeSpace(mission.arena, placed.position_m[b], placed.yaw_rad[b], substeps)
                for b in range(len(seeds))]
    physics = SpaceBatch(episodes)
    sensing = BatchSensing((mission,) * len(seeds), checked, mission.num_robots)
    command = straight_ahead(len(seeds), mission.num_robots)
    timer = _PhaseTimer(physics, episodes)
    for step in range(steps + 1):
        if step > 0:
            timer.drive(command, sensing, step - 1)
        start = time.process_time()
        sensing.sense(*physics.pose_arrays(), step)
        timer.times['sensing'] += time.process_time() - start
    position, yaw = physics.pose_arrays()
    return timer.times, RobotPoses(position_m=position, yaw_rad=yaw)


class _PhaseTimer:
    """Drives a SpaceBatch as BatchSimulation does, timing the physics and its pymunk part.

    Physics is the wheel noise, the velocity write, the sub-steps and the read; pymunk is
    the sub-steps alone, each a bare `Space.step` (in place of `EpisodeSpace.advance`).
    """

    def __init__(self, physics: SpaceBatch, episodes: list[EpisodeSpace]) -> None:
        self.physics, self.episodes = physics, episodes
        self.times = {'sensing': 0.0, 'physics': 0.0, 'pymunk': 0.0}
        for episode in episodes:  # time each episode's sub-steps inside SpaceBatch.drive
            episode.advance = self._timed(bare_stepping(episode))  # type: ignore[method-assign]

    def _timed(self, advance: Callable[[], None]) -> Callable[[], None]:
        def timed() -> None:
            start = time.process_time()
            advance()
            self.times['pymunk'] += time.process_time() - start
        return timed

    def drive(self, command: WheelCommand, sensing: BatchSensing, step: int) -> None:
        start = time.process_time()
        speeds = command.wheel_speeds() * sensing.keys.wheel_factors(step)
        self.physics.drive(*body_velocity(speeds, self.physics.pose_arrays()[1]))
        self.times['physics'] += time.process_time() - start


def bare_stepping(episode: EpisodeSpace) -> Callable[[], None]:
    """Return a control step's sub-steps of `episode`, each a `Space.step` call.

    That is how a plain pymunk program steps; `EpisodeSpace.advance` computes the same bits.
    """
    space, substeps = episode.space, episode.substeps
    dt = CONTROL_PERIOD_S / substeps

    def advance() -> None:
        for _ in range(substeps):
            space.step(dt)
    return advance


def wrapper_cost(mission: Mission, steps: int, substeps: int) -> tuple[float, float]:
    """Return the CPU microseconds of one `EpisodeSpace.drive`, with bare and with our sub-steps.

    Twin episodes are stepped side by side, one with `bare_stepping`, one as the simulator
    steps; their poses must stay equal.
    """
    placed = initial_poses(mission, seed_array([1]))
    twins = [EpisodeSpace(mission.arena, placed.position_m[0], placed.yaw_rad[0], substeps)
             for _ in range(2)]
    twins[0].advance = bare_stepping(twins[0])  # type: ignore[method-assign]
    speeds = straight_ahead(1, mission.num_robots).wheel_speeds()[0]
    seconds = [0.0, 0.0]
    for _ in range(steps):
        for index, twin in enumerate(twins):
            velocity = body_velocity(speeds, twin.pose_arrays()[1])
            start = time.process_time()
            twin.drive(*velocity)
            seconds[index] += time.process_time() - start
            twin.refresh()  # outside the timing, for both
    if not twins[0].robot_poses().identical_to(twins[1].robot_poses()):
        raise SystemExit('EpisodeSpace.advance ended elsewhere than bare Space.step')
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
          f'{"sensing s/ep":>13} {"physics s/ep":>13} {"pymunk s/ep":>12} {"beyond pymunk":>14}')
    for num_episodes in args.batch_sizes:
        _print_row(mission, args, num_episodes)
    plain, ours = wrapper_cost(mission, args.steps, args.substeps)
    print(f"one episode's control step ({args.substeps} sub-steps, velocity write and "
          f'read): {plain:.1f} us with a Space.step per sub-step, {ours:.1f} us as '
          f'EpisodeSpace.advance runs them (one Space.step, then cpSpaceStep)')


def _print_row(mission: Mission, args: argparse.Namespace, num_episodes: int) -> None:
    seeds = list(range(1, num_episodes + 1))
    total, final = run_batch(mission, seeds, args.steps, args.substeps)
    times, mirrored = run_phases(mission, seeds, args.steps, args.substeps)
    if not final.identical_to(mirrored):
        raise SystemExit('the phase-by-phase run diverged from BatchSimulation')
    previous, speed_up = _previous(mission, args, num_episodes, final, total)
    per_episode = {phase: seconds / num_episodes for phase, seconds in times.items()}
    beyond = (total / num_episodes - per_episode['pymunk']) / per_episode['pymunk']
    print(f'{num_episodes:>3} {num_episodes / total:>7.3f} {previous} {speed_up:>9} '
          f'{total / num_episodes:>7.3f} {per_episode["sensing"]:>13.3f} '
          f'{per_episode["physics"]:>13.3f} {per_episode["pymunk"]:>12.3f} '
          f'{100.0 * beyond:>13.0f}%')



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
