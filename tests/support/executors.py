"""Seed-keyed forms of the executors' steps, for tests that drive one kind by hand.

The product keys a step's draws once per episode (`EpisodeKeys`) and plans it up to the
behaviours (`plan_tick`, `plan_step`); these wrappers key the draws from (seeds, robot ids,
step) and run the behaviours, so a test can state one step's inputs and outputs directly.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from maple_controller.execution.state_machines.compile import CompiledStateMachines
from maple_controller.execution.state_machines.step import (
    _slot_outcomes,
    MACHINE_STREAMS,
    MachineState,
    plan_step,
)
from maple_controller.execution.tables import IntArray
from maple_controller.execution.trees.compile import CompiledTrees
from maple_controller.execution.trees.tick import leaf_success as keyed_leaf_success
from maple_controller.execution.trees.tick import (
    plan_actions,
    plan_tick,
    TickResolution,
    TREE_STREAMS,
    TreeState,
)
from maple_controller.input_processing import ModuleInputs
from maple_controller.modules.behaviours import BehaviourState, run_behaviour_call
from maple_controller.modules.catalogue import ModuleProfile
from maple_controller.randomness import EpisodeKeys, StepDraws, Stream, uniform
from maple_controller.validation import BoolArray, FloatArray

Seeds = NDArray[np.uint64]


def step_draws(seeds: Seeds, robot_ids: IntArray, step: int, streams: tuple[Stream, ...]
               ) -> StepDraws:
    """One step's draws of `streams`, keyed as a controller keys them once per episode."""
    return EpisodeKeys.of(seeds, robot_ids, streams).at_step(step)


def tick_trees(trees: CompiledTrees, inputs: ModuleInputs, state: TreeState, seeds: Seeds,
               robot_ids: IntArray, step: int, profile: ModuleProfile
               ) -> tuple[FloatArray, TreeState]:
    """Tick every robot's tree once: (B, N, 2) wheel speeds and the new state."""
    draws = step_draws(seeds, robot_ids, step, TREE_STREAMS)
    call, new_state = plan_tick(trees, inputs, state, draws, profile)
    return run_behaviour_call(call, inputs, profile).wheel_speeds_m_s, new_state


def leaf_success(trees: CompiledTrees, inputs: ModuleInputs, candidates: BoolArray,
                 seeds: Seeds, robot_ids: IntArray, step: int, profile: ModuleProfile
                 ) -> BoolArray:
    """`trees.tick.leaf_success` with the draws keyed from the seeds."""
    draws = step_draws(seeds, robot_ids, step, TREE_STREAMS)
    return keyed_leaf_success(trees, inputs, candidates, draws, profile)


def run_actions(trees: CompiledTrees, inputs: ModuleInputs, resolution: TickResolution,
                state: BehaviourState, seeds: Seeds, robot_ids: IntArray, step: int,
                profile: ModuleProfile) -> tuple[FloatArray, BehaviourState]:
    """Run the drivers of a resolved tick: wheel speeds and the new behaviour state."""
    draws = step_draws(seeds, robot_ids, step, TREE_STREAMS)
    call, behaviour = plan_actions(trees, inputs, resolution, state, draws, profile)
    return run_behaviour_call(call, inputs, profile).wheel_speeds_m_s, behaviour


def step_machines(machines: CompiledStateMachines, inputs: ModuleInputs, state: MachineState,
                  seeds: Seeds, robot_ids: IntArray, step: int, profile: ModuleProfile
                  ) -> tuple[FloatArray, MachineState]:
    """Advance every robot's PFSM by one step: wheel speeds and the new state."""
    draws = step_draws(seeds, robot_ids, step, MACHINE_STREAMS)
    call, current, entering = plan_step(machines, inputs, state, draws, profile)
    output = run_behaviour_call(call, inputs, profile)
    return output.wheel_speeds_m_s, MachineState(current, entering, output.state)


def fired_transitions(machines: CompiledStateMachines, inputs: ModuleInputs,
                      state: MachineState, seeds: Seeds, robot_ids: IntArray, step: int,
                      profile: ModuleProfile) -> tuple[BoolArray, FloatArray]:
    """The transitions tested this step, robot-major: (B, N, T) fired and order keys."""
    draws = step_draws(seeds, robot_ids, step, MACHINE_STREAMS)
    fired, keys = _slot_outcomes(machines, inputs, state, draws, profile)
    return fired.transpose(1, 2, 0), keys.transpose(1, 2, 0)


def transition_keys(seeds: Seeds, robot_ids: IntArray, step: int, slots: IntArray
                    ) -> FloatArray:
    """The order key of each transition slot, as the step draws it."""
    return uniform(seeds, Stream.TRANSITION_ORDER, robot_ids, step, slots)


def transition_order(seed: int, robot_id: int, step: int, count: int) -> tuple[int, ...]:
    """The order in which a robot tests its state's `count` transitions at `step`."""
    keys = transition_keys(np.uint64(seed), np.int64(robot_id), step, np.arange(count))
    return tuple(int(slot) for slot in np.argsort(keys, kind='stable'))
