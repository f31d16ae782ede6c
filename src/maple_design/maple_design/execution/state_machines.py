"""Chocolate PFSMs stepped robot by robot in a compiled loop, inputs and behaviours included.

As `maple_controller.execution.state_machines.step`, bit for bit: on an entry step the
state's behaviour is reset and no transition is tested; otherwise each transition t of the
current state s fires on its draw s * 4 + t, and the one that fires with the smallest order
key (draw t on `Stream.TRANSITION_ORDER`) moves the robot, whose new state starts on the next
step. The current state's behaviour drives the wheels in either case.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from maple_controller.software.state_machine import MAX_TRANSITIONS
from maple_design.execution.input_processing import (
    FloatArray,
    input_scratch,
    InputHistories,
    ReadingArrays,
    robot_inputs,
)
from maple_design.execution.jit import compiled, inlined, step_key, uniform_from_step_key
from maple_design.execution.modules import fires, ProfileValues, run_behaviour

IntArray = NDArray[np.int64]


class MachineTables(NamedTuple):
    """The tables of `CompiledStateMachines` the kernel reads, K episodes of S states.

    Attributes:
        behaviour: (K, S) each state's behaviour code.
        parameter: (K, S) that behaviour's parameter.
        num_transitions: (K, S) each state's outgoing transitions.
        condition: (K, S, T) each transition's condition code.
        p: (K, S, T) its parameter p.
        w: (K, S, T) its parameter w.
        target: (K, S, T) the state it leads to.
    """

    behaviour: IntArray
    parameter: FloatArray
    num_transitions: IntArray
    condition: IntArray
    p: FloatArray
    w: FloatArray
    target: IntArray


class MachineState(NamedTuple):
    """What a PFSM keeps between steps, per robot, each (K, N), updated in place.

    Attributes:
        current: the current state.
        entering: bool, the robot entered `current` on this step (no transition is tested).
        turn_steps_left: the current behaviour's exploration turn steps left.
        turn_left: bool, its turn direction.
    """

    current: IntArray
    entering: NDArray[np.bool_]
    turn_steps_left: IntArray
    turn_left: NDArray[np.bool_]


@compiled
def _transition(k: int, current: int, tables: MachineTables, inputs: FloatArray,
                profile: ProfileValues, condition_key: np.uint64, order_key: np.uint64) -> int:
    """Return the transition of state `current` that fires first in key order, or -1."""
    num_transitions, condition, p, w = (tables.num_transitions, tables.condition, tables.p,
                                        tables.w)
    chosen, smallest = -1, math.inf
    for slot in range(num_transitions[k, current]):
        if fires(condition[k, current, slot], inputs, p[k, current, slot],
                 w[k, current, slot], profile, condition_key,
                 current * MAX_TRANSITIONS + slot):
            order = uniform_from_step_key(order_key, np.uint64(slot))
            if order < smallest:
                chosen, smallest = slot, order
    return chosen


@inlined
def _machine_robot(k: int, i: int, tables: MachineTables, state: MachineState,
                   inputs: FloatArray, profile: ProfileValues, step_keys: tuple
                   ) -> tuple[float, float]:
    """Step robot i of episode k's PFSM; return its wheels."""
    behaviour, parameter, target = tables.behaviour, tables.parameter, tables.target
    current, entering = state.current, state.entering
    turn_steps_left, turn_left = state.turn_steps_left, state.turn_left
    condition_key, order_key, turn_key = step_keys
    now = current[k, i]
    chosen = -1
    if entering[k, i]:
        turn_steps_left[k, i], turn_left[k, i] = 0, False
    else:
        chosen = _transition(k, now, tables, inputs, profile, condition_key, order_key)
    left, right, steps_left, new_turn_left = run_behaviour(
        behaviour[k, now], inputs, parameter[k, now], turn_steps_left[k, i], turn_left[k, i],
        turn_key, profile)
    turn_steps_left[k, i], turn_left[k, i] = steps_left, new_turn_left
    entering[k, i] = chosen >= 0
    if chosen >= 0:
        current[k, i] = target[k, now, chosen]
    return left, right


@compiled
def step_state_machines(readings: ReadingArrays, robot_ids: IntArray, episodes: IntArray,
                        histories: InputHistories, units: FloatArray,
                        profile: ProfileValues, keys: NDArray[np.uint64], step: np.uint64,
                        tables: MachineTables, state: MachineState, wheels: FloatArray
                        ) -> None:
    """Run one step of the K episodes of a batch that run PFSMs.

    Args:
        readings: as `trees.step_maple_trees`.
        robot_ids: as `trees.step_maple_trees`.
        episodes: as `trees.step_maple_trees`.
        histories: as `trees.step_maple_trees`.
        units: as `trees.step_maple_trees`.
        profile: the module profile.
        keys: (3, K, N) uint64 `EpisodeKeys` on `MACHINE_STREAMS`.
        step: the control step.
        tables: the `MachineTables` of these episodes.
        state: their `MachineState`, updated in place.
        wheels: (B, N, 2) out, the wheel speeds of these episodes' robots, m/s.
    """
    terms, inputs = input_scratch(readings)
    for k in range(episodes.size):
        b = episodes[k]
        for i in range(robot_ids.shape[1]):
            robot_inputs(readings, robot_ids[b, i], b, i, histories.ground, histories.messages,
                         units, terms, inputs)
            step_keys = (step_key(keys[0, k, i], step), step_key(keys[1, k, i], step),
                         step_key(keys[2, k, i], step))
            wheels[b, i, 0], wheels[b, i, 1] = _machine_robot(k, i, tables, state, inputs,
                                                              profile, step_keys)
