"""Per-robot scalar interpreters of trees and PFSMs: the reference of the vectorised controller.

Robot by robot, on the same batched input processing as the controller:

- a Maple (or any) tree is ticked by `oracles.tree_tick.tick` (the scalar reference
  interpreter), with leaves decided and behaviours run by the same module functions on that
  robot alone (`ScalarTreeRobot`);
- a Chocolate PFSM runs its state's behaviour, then (not on an entry step) tests its
  transitions lazily in the keyed order until the first true one (`ScalarMachineRobot`).

`run_scalar` gives the wheel speeds of a batch; the vectorised controller must give the same
bits (`tests/maple_controller/test_controller.py`, and `bench/bench_controller.py`, which
times both). `synthetic_readings` is the readings sequence of the bench and of
`test_object_interpreter.py`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from maple_controller.execution.trees.compile import flatten_tree
from maple_controller.input_processing import initial_input_state, ModuleInputs, process_readings
from maple_controller.modules.behaviours import BehaviourState, initial_behaviour_state
from maple_controller.modules.catalogue import ModuleProfile, profile_by_name
from maple_controller.randomness import Stream, uniform
from maple_controller.reference_model import SensorReadings, WheelCommand
from maple_controller.software import ControlSoftware
from maple_controller.software.behaviour_tree import (
    ActionNode,
    BehaviourTree,
    ConditionNode,
    Leaf,
    NodeStatus,
)
from maple_controller.software.state_machine import MAX_TRANSITIONS, StateMachine
from maple_controller.validation import FloatArray
from oracles.modules import behaviour_function, evaluate_condition
from oracles.tree_tick import tick
from support.executors import transition_order

PROFILE = 'automode'
"""The module profile the scalar interpreters run (the bench's)."""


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
