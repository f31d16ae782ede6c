"""Benchmark the batch path's compiled controller against the robot's numpy controller.

Run: `ros2_ws/enter python bench/bench_compiled_controller.py [--steps 40] [--repeats 3]`
(`--episodes B` for another batch size, 64 by default; `--episode-steps T` also times T steps
of a simulated foraging episode at 2 physics sub-steps driven by each controller).

Issue 23, item 1: the control software costs about half of an episode at 2 physics
sub-steps, hundreds of small numpy calls per batch step. Measured side by side in one run, in
process CPU time, best of `--repeats` alternating runs, on the same pre-generated synthetic
readings (`oracles.scalar_controller.synthetic_readings`), B episodes x 20 robots:

1. `make_controller(...)`, the numpy controller the robot and the graph path run;
2. `make_design_controller(...)`, one compiled kernel per kind (`maple_design.execution`).

Batches: sampled Maple trees (Maple's short tick), sampled Maple-FL trees (the general
tick), sampled Chocolate PFSMs, EvoStick's initial networks, and a mix of the four. Both must
give the same wheel commands bit for bit; the script checks it, then prints milliseconds per
batch step of each and their ratio. The first call of each kernel (compiled, or loaded from
numba's cache) is made before timing.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
import gc
import time

import _oracle_path  # noqa: F401 (puts tests/ on the path for oracles)

from maple_controller.allocator import keep_freed_memory
from maple_controller.execution.controller import Controller, make_controller
from maple_controller.reference_model import SensorReadings, WheelCommand
from maple_controller.software import ControlSoftware
from maple_controller.software.neural_network import NeuralNetwork
from maple_design.episodes.missions import cached_mission
from maple_design.execution.controller import make_design_controller
from maple_design.methods.evostick import initial_weights
from maple_design.methods.methods import METHODS
from maple_design.race.sampling import sample_uniform
from maple_sim.simulation import BatchSimulation
from oracles.scalar_controller import synthetic_readings

NUM_ROBOTS = 20
PROFILE = 'automode'
SAMPLING_SEED = 23
MakeController = Callable[..., Controller]


def sampled(method: str, count: int) -> list[ControlSoftware]:
    """Return `count` software of a method: uniform configurations, or EvoStick's networks."""
    if method == 'evostick':
        return [NeuralNetwork(tuple(w)) for w in initial_weights(SAMPLING_SEED, count)]
    space = METHODS[method].space
    return [METHODS[method].software_from_configuration(candidate.configuration)
            for candidate in sample_uniform(space, count, 1, SAMPLING_SEED)]


def batches(num_episodes: int) -> dict[str, list[ControlSoftware]]:
    """Return the benchmark's batches by name."""
    kinds = {name: sampled(method, num_episodes) for name, method in (
        ('maple', 'maple'), ('maple-fl (general tick)', 'maple-fl'),
        ('chocolate', 'chocolate'), ('evostick', 'evostick'))}
    names = list(kinds)
    mix = [kinds[names[b % len(names)]][b] for b in range(num_episodes)]
    return {**kinds, 'mix of the four': mix}


def timed_steps(make: MakeController, software: Sequence[ControlSoftware],
                sequence: Sequence[SensorReadings]) -> tuple[float, list[WheelCommand]]:
    """Return the CPU seconds of stepping a fresh controller over the sequence, and its commands.

    Step 0 is made before the clock starts (kernel compilation or cache loading).
    """
    controller = make(software, PROFILE, num_robots=NUM_ROBOTS)
    controller.reset(list(range(len(software))))
    commands = [controller.step(sequence[0], 0)]
    gc.collect()
    start = time.process_time()
    commands += [controller.step(readings, step)
                 for step, readings in enumerate(sequence[1:], start=1)]
    return time.process_time() - start, commands


def same_commands(first: list[WheelCommand], second: list[WheelCommand]) -> bool:
    """Return True when both runs gave the same commands bit for bit."""
    return all(a.identical_to(b) for a, b in zip(first, second, strict=True))


def best_of(software: Sequence[ControlSoftware], sequence: Sequence[SensorReadings],
            repeats: int) -> tuple[float, float]:
    """Return the best seconds per step of the numpy and compiled controllers (alternating)."""
    best = [float('inf'), float('inf')]
    for _ in range(repeats):
        results = [timed_steps(make, software, sequence)
                   for make in (make_controller, make_design_controller)]
        if not same_commands(results[0][1], results[1][1]):
            raise SystemExit('the compiled controller gave other commands: a bug')
        best = [min(b, seconds) for b, (seconds, _) in zip(best, results, strict=True)]
    return best[0] / (len(sequence) - 1), best[1] / (len(sequence) - 1)


def episode_seconds(make: MakeController, software: Sequence[ControlSoftware],
                    steps: int) -> float:
    """Return the CPU seconds of `steps` steps of a foraging batch at 2 sub-steps."""
    mission = cached_mission('foraging')
    seeds = list(range(len(software)))
    simulation = BatchSimulation(substeps=2)
    readings = simulation.reset(mission, seeds)
    controller = make(software, PROFILE, num_robots=mission.num_robots)
    controller.reset(seeds)
    readings = simulation.step(controller.step(readings, 0))
    gc.collect()
    start = time.process_time()
    for step in range(1, steps):
        readings = simulation.step(controller.step(readings, step))
    return time.process_time() - start


def main() -> None:
    """Print milliseconds per batch step of both controllers, per batch, and their ratio."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--steps', type=int, default=40)
    parser.add_argument('--repeats', type=int, default=3)
    parser.add_argument('--episodes', type=int, default=64)
    parser.add_argument('--episode-steps', type=int, default=0)
    arguments = parser.parse_args()
    keep_freed_memory()  # as the design's processes do
    sequence = synthetic_readings(1, arguments.episodes, NUM_ROBOTS, arguments.steps)
    print(f'B = {arguments.episodes}, N = {NUM_ROBOTS}, ms per batch step (CPU), '
          f'best of {arguments.repeats}; commands identical bit for bit')
    print(f'{"batch":<26}{"numpy":>10}{"compiled":>10}{"ratio":>8}')
    for name, software in batches(arguments.episodes).items():
        numpy_seconds, compiled_seconds = best_of(software, sequence, arguments.repeats)
        print(f'{name:<26}{1e3 * numpy_seconds:>10.2f}{1e3 * compiled_seconds:>10.2f}'
              f'{numpy_seconds / compiled_seconds:>7.1f}x')
    if arguments.episode_steps:
        software = sampled('maple', arguments.episodes)
        times = [episode_seconds(make, software, arguments.episode_steps)
                 for make in (make_controller, make_design_controller)]
        print(f'foraging episode of Maple trees, {arguments.episode_steps} steps at 2 '
              f'sub-steps: numpy {times[0]:.2f} s, compiled {times[1]:.2f} s CPU')


if __name__ == '__main__':
    main()
