"""Benchmark the vectorised controller against a per-robot loop over the scalar interpreters.

Run: `ros2_ws/enter python bench/bench_controller.py [--steps 40]`.

Measured side by side in one run, for a Maple tree and a Chocolate PFSM, at B = 1 and
B = 32 episodes of N = 20 robots, on the same pre-generated synthetic readings:

1. `make_controller(...).step` (input processing plus the vectorised executor);
2. the same work robot by robot: the same batched input processing, then for every robot
   `software.tree_tick.tick` (the scalar reference interpreter) with leaves decided and
   behaviours run by the same module functions on that robot alone, or a scalar PFSM step
   that tests transitions lazily in the keyed order.

Both paths must give the same wheel speeds bit for bit; the script checks it and prints
robot-steps per second of each path and their ratio.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
import time

import numpy as np

from maple_controller.execution.compiled import flatten_tree
from maple_controller.execution.controller import make_controller
from maple_controller.execution.fsm_executor import transition_order
from maple_controller.input_processing import initial_input_state, ModuleInputs, process_readings
from maple_controller.modules.behaviours import (
    behaviour_function,
    BehaviourState,
    initial_behaviour_state,
)
from maple_controller.modules.catalogue import ModuleProfile, profile_by_name
from maple_controller.modules.conditions import evaluate_condition
from maple_controller.randomness import Stream, uniform
from maple_controller.reference_model import SensorReadings, WheelCommand
from maple_controller.software import ControlSoftware
from maple_controller.software.automode_string import parse_software
from maple_controller.software.behaviour_tree import (
    ActionNode,
    BehaviourTree,
    ConditionNode,
    Leaf,
    NodeStatus,
)
from maple_controller.software.state_machine import MAX_TRANSITIONS, StateMachine
from maple_controller.software.tree_tick import tick
from maple_controller.validation import FloatArray

MAPLE_TREE = (
    '--nroot 3 --nchildroot 4 '
    '--n0 0 --nchild0 2 --n00 6 --c00 0 --p00 0.6 --n01 5 --a01 0 --rwm01 20 --p01 0 '
    '--n1 0 --nchild1 2 --n10 6 --c10 3 --p10 3 --w10 5 --n11 5 --a11 4 --att11 3 --p11 0 '
    '--n2 0 --nchild2 2 --n20 6 --c20 5 --p20 0.3 --n21 5 --a21 2 --p21 0 '
    '--n3 0 --nchild3 2 --n30 6 --c30 2 --p30 0.8 --n31 5 --a31 5 --rep31 2 --p31 0')
CHOCOLATE_PFSM = (
    '--nstates 4 --s0 0 --rwm0 30 --n0 2 --n0x0 0 --c0x0 0 --p0x0 0.5 '
    '--n0x1 1 --c0x1 3 --p0x1 2 --w0x1 4 '
    '--s1 4 --att1 3 --n1 2 --n1x0 0 --c1x0 5 --p1x0 0.1 --n1x1 2 --c1x1 1 --p1x1 0.4 '
    '--s2 2 --n2 1 --n2x0 0 --c2x0 2 --p2x0 0.7 '
    '--s3 5 --rep3 2 --n3 2 --n3x0 1 --c3x0 4 --p3x0 2 --w3x0 3 --n3x1 2 --c3x1 5 --p3x1 0.2')
BATCH_SIZES = (1, 32)
NUM_ROBOTS = 20
PROFILE = 'automode'


def synthetic_readings(seed: int, num_episodes: int, num_robots: int,
                       steps: int) -> list[SensorReadings]:
    """Return readings with obstacles, light, changing floors and messages, one per step."""
    rng = np.random.default_rng(seed)
    shape = (num_episodes, num_robots)
    floor = rng.choice([0.0, 0.498, 1.0], size=shape)
    sequence = []
    for _ in range(steps):
        floor = np.where(rng.random(shape) < 0.15, rng.choice([0.0, 0.498, 1.0], size=shape),
                         floor)
        received = rng.random((*shape, num_robots)) < 0.3
        sequence.append(SensorReadings(
            proximity=np.where(rng.random((*shape, 8)) < 0.2, rng.random((*shape, 8)), 0.0),
            light=np.where(rng.random((*shape, 8)) < 0.4, rng.random((*shape, 8)), 0.0),
            ground=np.clip(floor[..., None] + rng.uniform(-0.05, 0.05, (*shape, 3)), 0.0, 1.0),
            rab_received=received,
            rab_range_cm=np.where(received, rng.uniform(-7.0, 63.0, received.shape), 0.0),
            rab_bearing_rad=np.where(received, rng.uniform(-3.1, 3.1, received.shape), 0.0)))
    return sequence


def run_vectorised(software: list[ControlSoftware], seeds: list[int],
                   sequence: list[SensorReadings]) -> FloatArray:
    """Return (steps, B, N, 2) wheel speeds from the vectorised controller."""
    controller = make_controller(software, PROFILE, num_robots=sequence[0].num_robots)
    controller.reset(seeds)
    return np.stack([controller.step(readings, step).wheel_speeds()
                     for step, readings in enumerate(sequence)])


@dataclass
class ScalarTreeRobot:
    """One robot ticking its tree with `tree_tick.tick`, modules evaluated on it alone."""

    tree: BehaviourTree
    seed: int
    robot_id: int
    profile: ModuleProfile
    memory: dict[str, int] = field(default_factory=dict)
    states: dict[str, BehaviourState] = field(default_factory=dict)

    def __post_init__(self) -> None:
        """Index the nodes by path (the draw slot of a leaf is its preorder index)."""
        self.index = {entry.path: j for j, entry in enumerate(flatten_tree(self.tree))}
        self.leaves = {entry.path: entry.node for entry in flatten_tree(self.tree)}

    def step(self, inputs: ModuleInputs, step: int) -> FloatArray:
        """Tick once; return the (2,) wheel speeds."""
        def outcome(path: str, leaf: Leaf) -> bool:
            slot = self.index[path]
            if isinstance(leaf, ConditionNode):
                values = dict(leaf.parameters)
                return bool(evaluate_condition(
                    leaf.condition, inputs, values.get('p', 0.0), values.get('w', 0.0),
                    self.seed, self.robot_id, step, slot, self.profile)[0])
            draw = uniform(self.seed, Stream.ACTION_SUCCESS, self.robot_id, step, slot)
            return bool(draw < leaf.success_probability)

        result = tick(self.tree, self.memory, outcome)
        self.memory = dict(result.memory)
        wheels = np.zeros(2)
        for path in result.actions:
            wheels = self._run_action(path, inputs, step)
        return wheels if result.status is NodeStatus.RUNNING else np.zeros(2)

    def _run_action(self, path: str, inputs: ModuleInputs, step: int) -> FloatArray:
        action = self.leaves[path]
        assert isinstance(action, ActionNode)
        state = self.states.get(path, initial_behaviour_state((1,)))
        parameter = action.parameters[0][1] if action.parameters else 0.0
        output = behaviour_function(action.behaviour)(
            inputs, np.full(1, parameter), state, self.seed, self.robot_id, step, self.profile)
        self.states[path] = output.state
        return output.wheel_speeds_m_s[0]


@dataclass
class ScalarMachineRobot:
    """One robot stepping its PFSM, transitions tested lazily in the keyed order."""

    machine: StateMachine
    seed: int
    robot_id: int
    profile: ModuleProfile
    current: int = 0
    entering: bool = True
    state: BehaviourState = field(default_factory=lambda: initial_behaviour_state((1,)))

    def step(self, inputs: ModuleInputs, step: int) -> FloatArray:
        """Run the behaviour, then (not on an entry step) test transitions; return wheels."""
        here = self.machine.states[self.current]
        if self.entering:
            self.state = initial_behaviour_state((1,))
        parameter = here.parameters[0][1] if here.parameters else 0.0
        output = behaviour_function(here.behaviour)(
            inputs, np.full(1, parameter), self.state, self.seed, self.robot_id, step,
            self.profile)
        self.state, tested, self.entering = output.state, not self.entering, False
        order = transition_order(self.seed, self.robot_id, step, len(here.transitions))
        for slot in order if tested else ():
            transition = here.transitions[slot]
            values = dict(transition.parameters)
            if evaluate_condition(transition.condition, inputs, values.get('p', 0.0),
                                  values.get('w', 0.0), self.seed, self.robot_id, step,
                                  self.current * MAX_TRANSITIONS + slot, self.profile)[0]:
                self.current, self.entering = transition.target, True
                break
        return output.wheel_speeds_m_s[0]


def run_scalar(software: list[ControlSoftware], seeds: list[int],
               sequence: list[SensorReadings]) -> FloatArray:
    """Return (steps, B, N, 2) wheel speeds from per-robot scalar interpreters."""
    num_episodes, num_robots = sequence[0].num_episodes, sequence[0].num_robots
    profile = profile_by_name(PROFILE)
    kind: Callable[..., ScalarTreeRobot | ScalarMachineRobot] = (
        ScalarTreeRobot if isinstance(software[0], BehaviourTree) else ScalarMachineRobot)
    robots = [[kind(software[b], seeds[b], n, profile) for n in range(num_robots)]
              for b in range(num_episodes)]
    ids = np.arange(num_robots)
    input_state = initial_input_state(num_episodes, num_robots)
    wheels = np.zeros((len(sequence), num_episodes, num_robots, 2))
    for step, readings in enumerate(sequence):
        inputs, input_state = process_readings(readings, input_state, ids)
        speeds = np.array([[robots[b][n].step(inputs.take(([b], [n])), step)
                            for n in range(num_robots)] for b in range(num_episodes)])
        wheels[step] = WheelCommand.from_wheel_speeds(speeds).wheel_speeds()
    return wheels


def timed(function: Callable[[], FloatArray], repeats: int) -> tuple[float, FloatArray]:
    """Return the best wall time over `repeats` calls, and the last result."""
    best, result = float('inf'), np.zeros(0)
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def main() -> None:
    """Print robot-steps per second of both paths, side by side."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--steps', type=int, default=40)
    steps = parser.parse_args().steps
    print(f'N = {NUM_ROBOTS} robots, {steps} steps, profile {PROFILE}; robot-steps/s (best of '
          f'3 for vectorised, 1 for scalar)')
    print(f'{"software":<16}{"B":>4}{"vectorised":>14}{"scalar loop":>14}{"ratio":>9}  equal')
    for name, text in (('Maple tree', MAPLE_TREE), ('Chocolate PFSM', CHOCOLATE_PFSM)):
        for num_episodes in BATCH_SIZES:
            software = [parse_software(text)] * num_episodes
            seeds = list(range(1, num_episodes + 1))
            sequence = synthetic_readings(7, num_episodes, NUM_ROBOTS, steps)
            work = num_episodes * NUM_ROBOTS * steps
            fast, fast_out = timed(partial(run_vectorised, software, seeds, sequence), 3)
            slow, slow_out = timed(partial(run_scalar, software, seeds, sequence), 1)
            equal = fast_out.tobytes() == slow_out.tobytes()
            print(f'{name:<16}{num_episodes:>4}{work / fast:>14,.0f}{work / slow:>14,.0f}'
                  f'{slow / fast:>8.1f}x  {equal}')


if __name__ == '__main__':
    main()
