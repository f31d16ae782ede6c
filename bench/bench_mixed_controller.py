"""Benchmark the vectorised controller on a mixed batch against an object-per-node interpreter.

Run: `ros2_ws/enter python bench/bench_mixed_controller.py [--steps 40] [--repeats 3]`
(`--episodes B` times another batch size; the issue's is 64; `--scaling 1,4,16,64` also
prints the cost per step of batches of sampled Maple trees of those sizes;
`--glibc-defaults` leaves glibc's heap thresholds as they are, see below).

Issue 4, "Numbers": the execution cost per robot-step of a batch of 64 episodes x 20 robots
mixing Maple trees, Chocolate PFSMs and EvoStick networks, against an interpreter ticking
each robot's software as objects in Python (py_trees style): at least 20x faster.

Measured side by side in one run, on the same pre-generated synthetic readings (as
`bench_controller.py` makes them), in process CPU time, best of `--repeats` alternating runs:

1. `make_controller(...)` (a `MixedController`: one vectorised sub-batch per kind), stepped
   on the (B, N) readings; trees of Maple's own structure run Maple's short
   tick (each kind's row of Maple trees also times them by the general tick);
2. `oracles.object_interpreter.ObjectSwarm`: every robot with its own input processing, its own
   object graph (tree nodes, PFSM states and transitions, or network) and its own keyed
   draws, stepped robot by robot on its own readings (split from the batch beforehand, as a
   robot receives them, so neither path pays for building its input).

The process first fixes glibc's heap thresholds (`maple_controller.allocator`), as the
project's design and episode processes do: with glibc's adaptive defaults, a step of this
batch may fault in the pages of its few-hundred-kB arrays afresh. Both paths run in this one
process, under the same setting.

The mix: episodes take turns Maple, Chocolate, EvoStick; trees and PFSMs are the examples
of `bench_controller.py` and of the reference (facts c.3), then configurations sampled
uniformly from the methods' irace grammars (what a race's first iteration evaluates);
networks are EvoStick's initial population. Both paths must give the same wheel commands
bit for bit; the script checks it, then prints robot-steps per second and the ratio, for the
whole controller and split into input processing and control software, and per kind.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from functools import partial
import gc
import time

import _oracle_path  # noqa: F401 (puts tests/ on the path for oracles)
from bench_controller import CHOCOLATE_PFSM, MAPLE_TREE
import numpy as np

from maple_controller.allocator import keep_freed_memory
from maple_controller.execution.controller import BatchController, make_controller
from maple_controller.execution.trees.compile import compile_trees
from maple_controller.execution.trees.tick import TreeExecutor
from maple_controller.input_processing import initial_input_state, process_readings
from maple_controller.modules.catalogue import profile_by_name
from maple_controller.reference_model import READINGS_FIELDS, SensorReadings, WheelCommand
from maple_controller.software import ControlSoftware
from maple_controller.software.automode_string import parse_software
from maple_controller.software.behaviour_tree import BehaviourTree
from maple_controller.software.neural_network import NeuralNetwork
from maple_controller.software.state_machine import StateMachine
from maple_design.methods.evostick import initial_weights
from maple_design.methods.methods import method_by_name
from maple_design.race.sampling import sample_uniform
from oracles.object_interpreter import ObjectSwarm, robot_readings, RobotReading, RobotSenses
from oracles.scalar_controller import synthetic_readings

NUM_EPISODES = 64
NUM_ROBOTS = 20
PROFILE = 'automode'
FACTS_FSM = ('--nstates 2 --s0 0 --rwm0 4 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.57 '
             '--s1 2 --n1 1 --n1x0 0 --c1x0 2 --p1x0 0.57')
FACTS_BT = ('--nroot 3 --nchildroot 1 --n0 0 --nchild0 2 --n00 6 --c00 5 --p00 0.26 '
            '--n01 5 --a01 1 --p01 0')
KINDS = (('Maple trees', BehaviourTree), ('Chocolate PFSMs', StateMachine),
         ('EvoStick networks', NeuralNetwork))

Commands = list[WheelCommand]


def sampled_software(method: str, count: int, seed: int) -> list[ControlSoftware]:
    """Return `count` software sampled uniformly from a method's grammar."""
    design = method_by_name(method)
    assert design.space is not None
    if count < 1:
        return []
    return [design.software_from_configuration(candidate.configuration)
            for candidate in sample_uniform(design.space, count, 1, seed)]


def mixed_software(num_episodes: int, seed: int) -> list[ControlSoftware]:
    """Return B control software taking turns Maple, Chocolate, EvoStick (see the docstring)."""
    per_kind = -(-num_episodes // len(KINDS))
    maple = [parse_software(text) for text in (MAPLE_TREE, FACTS_BT)][:per_kind]
    maple += sampled_software('maple', per_kind - len(maple), seed)
    chocolate = [parse_software(text) for text in (CHOCOLATE_PFSM, FACTS_FSM)][:per_kind]
    chocolate += sampled_software('chocolate', per_kind - len(chocolate), seed)
    evostick = [NeuralNetwork(tuple(row)) for row in initial_weights(seed, per_kind).tolist()]
    turns = [item for trio in zip(maple, chocolate, evostick, strict=True) for item in trio]
    return turns[:num_episodes]


def cpu_timed(function: Callable[[], Commands]) -> tuple[float, Commands]:
    """Return the process CPU seconds `function` takes, and its result."""
    gc.collect()
    start = time.process_time()
    result = function()
    return time.process_time() - start, result


def vectorised_run(software: list[ControlSoftware], seeds: list[int],
                   sequence: list[SensorReadings]) -> Callable[[], Commands]:
    """Return a run of `make_controller(...)` over the sequence (reset before, not timed)."""
    def run() -> Commands:
        return [controller.step(readings, step) for step, readings in enumerate(sequence)]

    controller = make_controller(software, PROFILE, num_robots=NUM_ROBOTS)
    controller.reset(seeds)
    return run


def general_tick_run(software: list[ControlSoftware], seeds: list[int],
                     sequence: list[SensorReadings]) -> Callable[[], Commands]:
    """Return a run of trees by the general tick (`trees.tick`) (that of other structures)."""
    def run() -> Commands:
        return [controller.step(readings, step) for step, readings in enumerate(sequence)]

    controller = BatchController(TreeExecutor(compile_trees(software)), profile_by_name(PROFILE),
                                 NUM_ROBOTS)
    controller.reset(seeds)
    return run


def object_run(software: list[ControlSoftware], seeds: list[int],
               per_robot: list[list[list[RobotReading]]]) -> Callable[[], Commands]:
    """Return a run of the object interpreter over the per-robot readings (built before)."""
    def run() -> Commands:
        return [swarm.step_robots(readings, step) for step, readings in enumerate(per_robot)]

    swarm = ObjectSwarm(software, PROFILE, NUM_ROBOTS)
    swarm.reset(seeds)
    return run


def kind_groups(software: Sequence[ControlSoftware]) -> list[np.ndarray]:
    """Return the episodes of each kind, as `make_controller` groups them."""
    kinds = [type(item) for item in software]
    return [np.array([b for b, k in enumerate(kinds) if k is kind])
            for kind in dict.fromkeys(kinds)]


def vectorised_inputs_run(software: list[ControlSoftware],
                          sequence: list[SensorReadings]) -> Callable[[], Commands]:
    """Return a run of the `MixedController`'s input processing alone (split, RM1.2)."""
    def run() -> Commands:
        states = [initial_input_state(len(group), NUM_ROBOTS) for group in groups]
        for readings in sequence:
            for index, group in enumerate(groups):
                part = SensorReadings(**{name: getattr(readings, name)[group]
                                         for name in READINGS_FIELDS})
                states[index] = process_readings(part, states[index], ids)[1]
        return []

    groups, ids = kind_groups(software), np.arange(NUM_ROBOTS)
    return run


def whole_inputs_run(sequence: list[SensorReadings]) -> Callable[[], Commands]:
    """Return a run of the input processing in one pass over the whole batch (breakdown only)."""
    def run() -> Commands:
        state = initial_input_state(sequence[0].num_episodes, NUM_ROBOTS)
        for readings in sequence:
            state = process_readings(readings, state, ids)[1]
        return []

    ids = np.arange(NUM_ROBOTS)
    return run


def object_inputs_run(per_robot: list[list[list[RobotReading]]]) -> Callable[[], Commands]:
    """Return a run of the per-robot input processing alone (`RobotSenses`)."""
    def run() -> Commands:
        senses = [[RobotSenses(n) for n in range(NUM_ROBOTS)] for _ in per_robot[0]]
        for readings in per_robot:
            for robots, episode in zip(senses, readings, strict=True):
                for robot, reading in zip(robots, episode, strict=True):
                    robot.process(reading)
        return []

    return run


def best_of(runs: Sequence[Callable[[], Callable[[], Commands]]], repeats: int
            ) -> tuple[list[float], list[Commands]]:
    """Time each run `repeats` times, alternating between them; return best times, results."""
    best, results = [float('inf')] * len(runs), [[] for _ in runs]
    for _ in range(repeats):
        for index, make_run in enumerate(runs):
            seconds, results[index] = cpu_timed(make_run())
            best[index] = min(best[index], seconds)
    return best, results


def identical(first: Commands, second: Commands) -> bool:
    """Return True when both sequences of commands are equal bit for bit."""
    return len(first) == len(second) and all(
        a.identical_to(b) for a, b in zip(first, second, strict=True))


def report_row(name: str, fast: float, slow: float, work: int) -> str:
    """Return one table row: microseconds per robot-step of each path and the ratio."""
    return (f'{name:<26}{1e6 * fast / work:>11.2f} us{1e6 * slow / work:>11.2f} us'
            f'{slow / fast:>9.1f}x')


def whole_batch(software: list[ControlSoftware], sequence: list[SensorReadings],
                repeats: int) -> None:
    """Time and check the whole mixed batch; print the table."""
    seeds = list(range(1, len(software) + 1))
    per_robot = [robot_readings(readings) for readings in sequence]
    work = len(software) * NUM_ROBOTS * len(sequence)
    (fast, slow, fast_in, slow_in, whole_in), (fast_out, slow_out, *_) = best_of([
        partial(vectorised_run, software, seeds, sequence),
        partial(object_run, software, seeds, per_robot),
        partial(vectorised_inputs_run, software, sequence),
        partial(object_inputs_run, per_robot),
        partial(whole_inputs_run, sequence)], repeats)
    print(f'{"per robot-step":<26}{"vectorised":>14}{"objects":>14}{"ratio":>10}')
    print(report_row('whole controller', fast, slow, work))
    print(report_row('  input processing', fast_in, slow_in, work))
    print(report_row('  control software', fast - fast_in, slow - slow_in, work))
    print(f'  (input processing in one whole-batch pass, as MixedController runs it: '
          f'{1e6 * whole_in / work:.2f} us; the rest: {1e6 * (fast - whole_in) / work:.2f} us)')
    print(f'{"robot-steps/s":<26}{work / fast:>14,.0f}{work / slow:>14,.0f}')
    print(f'equal bit for bit: {identical(fast_out, slow_out)} ({work:,} robot-steps, '
          'linear and angular velocity)')


def by_kind(software: list[ControlSoftware], sequence: list[SensorReadings],
            repeats: int) -> None:
    """Time and check each kind's episodes alone; print one row per kind."""
    print('each kind alone (its episodes of the batch):')
    for (name, _), group in zip(KINDS, kind_groups(software), strict=True):
        part_software = [software[b] for b in group]
        part = [SensorReadings(**{field: getattr(readings, field)[group]
                                  for field in READINGS_FIELDS}) for readings in sequence]
        seeds = [int(b) + 1 for b in group]
        per_robot = [robot_readings(readings) for readings in part]
        runs = [partial(vectorised_run, part_software, seeds, part),
                partial(object_run, part_software, seeds, per_robot)]
        trees = all(isinstance(item, BehaviourTree) for item in part_software)
        if trees:  # Maple's trees run the short tick; time the general one beside it
            runs.append(partial(general_tick_run, part_software, seeds, part))
        (fast, slow, *rest), (fast_out, slow_out, *rest_out) = best_of(runs, repeats)
        work = len(group) * NUM_ROBOTS * len(sequence)
        print(f'{report_row(f"  {name} ({len(group)})", fast, slow, work)}  equal: '
              f'{identical(fast_out, slow_out)}')
        if trees:
            print(f'{report_row("    with the general tick", rest[0], slow, work)}  equal: '
                  f'{identical(rest_out[0], slow_out)}')


def maple_scaling(batch_sizes: Sequence[int], steps: int, repeats: int, seed: int) -> None:
    """Print the controller's CPU time per step for batches of sampled Maple trees.

    A design race runs small batches (one per worker and race step); this shows how much of
    a step's cost is fixed, whatever the batch size.
    """
    print('sampled Maple trees alone, by batch size (best of the repeats):')
    for size in batch_sizes:
        software = sampled_software('maple', size, seed)
        sequence = synthetic_readings(7, size, NUM_ROBOTS, steps)
        seeds = list(range(1, size + 1))
        (seconds,), _ = best_of([partial(vectorised_run, software, seeds, sequence)], repeats)
        print(f'  B = {size:>3}: {1e6 * seconds / steps:>7.0f} us per step, '
              f'{1e6 * seconds / (steps * size * NUM_ROBOTS):>6.2f} us per robot-step')


def main() -> None:
    """Print the side-by-side costs of both paths."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--steps', type=int, default=40)
    parser.add_argument('--repeats', type=int, default=3)
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--episodes', type=int, default=NUM_EPISODES)
    parser.add_argument('--glibc-defaults', action='store_true',
                        help="leave glibc's adaptive heap thresholds (no keep_freed_memory)")
    parser.add_argument('--scaling', metavar='B,B,...', default='',
                        type=lambda text: [int(size) for size in text.split(',') if size],
                        help='also time batches of sampled Maple trees of these sizes')
    args = parser.parse_args()
    kept = False if args.glibc_defaults else keep_freed_memory()
    software = mixed_software(args.episodes, args.seed)
    counts = ', '.join(f'{sum(isinstance(s, kind) for s in software)} {name}'
                       for name, kind in KINDS)
    sequence = synthetic_readings(7, args.episodes, NUM_ROBOTS, args.steps)
    print(f'B = {args.episodes} episodes ({counts}), N = {NUM_ROBOTS} robots, {args.steps} '
          f'steps, profile {PROFILE}')
    print(f'process CPU time, best of {args.repeats} alternating runs of each path; heap: '
          + ('fixed thresholds (keep_freed_memory)' if kept else "glibc's defaults"))
    whole_batch(software, sequence, args.repeats)
    by_kind(software, sequence, args.repeats)
    if args.scaling:
        maple_scaling(args.scaling, args.steps, args.repeats, args.seed)


if __name__ == '__main__':
    main()
