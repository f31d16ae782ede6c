"""Vectorised step of compiled Chocolate PFSMs over (B, N) robots (facts a.3, SPEC section 4).

Each step: the current state's behaviour runs (reset first on the step the state is
entered); on a step that is not an entry step the state's transitions are tested in a
random order and the first that fires moves the robot, whose new state's behaviour starts on
the next step. The order is a keyed permutation: transition slot t gets the key
`uniform(seed, Stream.TRANSITION_ORDER, robot, step, t)` and the slots are tested in
increasing key order (the order of `transition_order`), so "first true in that order" is
"the true transition with the smallest key". Every transition slot of every robot's
current state is evaluated in one table-driven pass (each by its own condition code), with
draw slot state * 4 + transition; a transition after the first true one, or of a robot
that does not test this step, is evaluated too, but its keyed draw cannot change anything.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from maple_controller.execution.compiled import CompiledStateMachines, IntArray
from maple_controller.input_processing import ModuleInputs
from maple_controller.modules.behaviours import (
    BehaviourCall,
    BehaviourState,
    initial_behaviour_state,
    reset_behaviour_state,
    run_behaviour_call,
)
from maple_controller.modules.catalogue import ModuleProfile
from maple_controller.modules.conditions import condition_probability
from maple_controller.randomness import (
    step_draws,
    StepDraws,
    Stream,
    uniform,
    uniform_from_step_keys,
)
from maple_controller.software.state_machine import MAX_TRANSITIONS
from maple_controller.validation import BoolArray, FloatArray

NO_TRANSITION = -1
"""`choose_transition`'s answer where no transition fires."""

MACHINE_STREAMS = (Stream.CONDITION_PROBABILITY, Stream.TRANSITION_ORDER,
                   Stream.EXPLORATION_TURN_STEPS)
"""The streams a step draws on."""

_CONDITION_STREAM, _ORDER_STREAM, _TURN_STREAM = MACHINE_STREAMS


@dataclass(frozen=True, eq=False)
class MachineState:
    """What the PFSMs of a batch remember between steps.

    Attributes:
        current: (B, N) int64, each robot's current state.
        entering: (B, N) bool, this step is the entry step of the current state.
        behaviour: (B, N) state of the current state's behaviour.
    """

    current: IntArray
    entering: BoolArray
    behaviour: BehaviourState


def initial_machine_state(machines: CompiledStateMachines, num_robots: int) -> MachineState:
    """Return the state at the start of an episode: entering state 0.

    Args:
        machines: the compiled batch.
        num_robots: N.

    Returns:
        A `MachineState` shaped (B, N).
    """
    shape = (machines.num_episodes, num_robots)
    return MachineState(np.zeros(shape, dtype=np.int64), np.ones(shape, dtype=np.bool_),
                        initial_behaviour_state(shape))


def transition_keys(seeds: NDArray[np.uint64], robot_ids: IntArray, step: int,
                    slots: IntArray) -> FloatArray:
    """Return the random key of each transition slot; lower keys are tested first.

    Args:
        seeds: (...) uint64 episode seed of each entry.
        robot_ids: (...) int64 robot ids.
        step: the control step.
        slots: (...) int64 transition index within its state.

    Returns:
        (...) float64 keys in [0, 1).
    """
    return uniform(seeds, Stream.TRANSITION_ORDER, robot_ids, step, slots)


def transition_order(seed: int, robot_id: int, step: int, count: int) -> tuple[int, ...]:
    """Return the order in which a robot tests its state's `count` transitions at `step`."""
    keys = transition_keys(np.uint64(seed), np.int64(robot_id), step, np.arange(count))
    return tuple(int(slot) for slot in np.argsort(keys, kind='stable'))


def choose_transition(fired: BoolArray, keys: FloatArray, axis: int = -1) -> IntArray:
    """Return the transition that fires first in key order, or `NO_TRANSITION`.

    Args:
        fired: (..., T) bool, the transition's condition fired (False for absent ones).
        keys: (..., T) float64 order keys.
        axis: the transition axis (the last by default).

    Returns:
        (...) int64 transition index.
    """
    masked = np.where(fired, keys, np.inf)
    return np.where(fired.any(axis=axis), masked.argmin(axis=axis), NO_TRANSITION)


def _state_rows(machines: CompiledStateMachines, current: IntArray) -> IntArray:
    """Return the flat index of (b, current[b, n]) in the (B, S) state tables: (B, N).

    Tables are read by `numpy.take` of flat indices: several times faster than indexing by
    (episode, state) arrays.
    """
    return np.arange(current.shape[0])[:, None] * machines.num_transitions.shape[1] + current


def _slot_cells(machines: CompiledStateMachines, rows: IntArray) -> IntArray:
    """Return the flat index of (b, current[b, n], t) in the (B, S, T) slot tables: (T, B, N).

    Slot-major, so that the passes over slots and robots broadcast the (B, N) inputs along
    whole contiguous (B, N) blocks (robot-major, numpy would loop over runs of T entries).
    """
    slots = machines.condition.shape[-1]
    return rows * slots + np.arange(slots)[:, None, None]


def fired_transitions(
    machines: CompiledStateMachines, inputs: ModuleInputs, state: MachineState,
    seeds: NDArray[np.uint64], robot_ids: IntArray, step: int, profile: ModuleProfile,
) -> tuple[BoolArray, FloatArray]:
    """Evaluate the current state's transitions of every robot that tests them this step.

    Every transition slot of every robot's current state is evaluated in one table-driven
    pass (each by its own condition code); only the tested ones keep their outcome and key.

    Args:
        machines: the compiled batch.
        inputs: (B, N) module inputs of this step.
        state: the state before the step.
        seeds: (B,) uint64 episode seeds.
        robot_ids: (B, N) int64 robot ids.
        step: the control step.
        profile: the module profile.

    Returns:
        (fired, keys): (B, N, T) bool, the transition fired (False on entry steps and for
        absent transitions), and (B, N, T) float64 order keys (inf where not tested).
    """
    draws = step_draws(seeds, robot_ids, step, MACHINE_STREAMS)
    return keyed_fired_transitions(machines, inputs, state, draws, profile)


def keyed_fired_transitions(
    machines: CompiledStateMachines, inputs: ModuleInputs, state: MachineState,
    draws: StepDraws, profile: ModuleProfile,
) -> tuple[BoolArray, FloatArray]:
    """Return `fired_transitions` with this step's draws keyed already (`MACHINE_STREAMS`)."""
    fired, keys = _slot_outcomes(machines, inputs, state, draws, profile)
    return fired.transpose(1, 2, 0), keys.transpose(1, 2, 0)


def _slot_outcomes(
    machines: CompiledStateMachines, inputs: ModuleInputs, state: MachineState,
    draws: StepDraws, profile: ModuleProfile,
) -> tuple[BoolArray, FloatArray]:
    """Return `keyed_fired_transitions` slot-major: (T, B, N) fired and order keys."""
    rows = _state_rows(machines, state.current)
    counts = np.take(machines.num_transitions, rows)
    slots = np.arange(machines.condition.shape[-1])[:, None, None]
    tested = (slots < counts) & ~state.entering
    if not tested.any():
        return tested, np.full(tested.shape, np.inf)
    current = state.current
    cells = _slot_cells(machines, rows)
    probability = condition_probability(
        np.take(machines.condition, cells), inputs, np.take(machines.p, cells),
        np.take(machines.w, cells), profile)
    # Both streams' draws in one pass: the conditions' by state and slot, the order keys by slot.
    keys = np.stack([draws.keys_of(_CONDITION_STREAM), draws.keys_of(_ORDER_STREAM)])
    draw, order = uniform_from_step_keys(
        keys[:, None], np.stack([current * MAX_TRANSITIONS + slots,
                                 np.broadcast_to(slots, tested.shape)]))
    return tested & (draw < probability), np.where(tested, order, np.inf)


def run_behaviours(
    machines: CompiledStateMachines, inputs: ModuleInputs, state: MachineState,
    seeds: NDArray[np.uint64], robot_ids: IntArray, step: int, profile: ModuleProfile,
) -> tuple[FloatArray, BehaviourState]:
    """Run every robot's current behaviour, all behaviours in one table-driven pass.

    The behaviour state is reset first where the robot enters its state this step.

    Args:
        machines: the compiled batch.
        inputs: (B, N) module inputs of this step.
        state: the state before the step.
        seeds: (B,) uint64 episode seeds.
        robot_ids: (B, N) int64 robot ids.
        step: the control step.
        profile: the module profile.

    Returns:
        (B, N, 2) float64 [left, right] wheel speeds in m/s, and the new behaviour state.
    """
    draws = step_draws(seeds, robot_ids, step, MACHINE_STREAMS)
    output = run_behaviour_call(behaviour_call(machines, state, draws), inputs, profile)
    return output.wheel_speeds_m_s, output.state


def behaviour_call(machines: CompiledStateMachines, state: MachineState,
                   draws: StepDraws) -> BehaviourCall:
    """Return the (B, N) call of every robot's current behaviour (reset on entry steps)."""
    rows = _state_rows(machines, state.current)
    return BehaviourCall(np.take(machines.behaviour, rows), np.take(machines.parameter, rows),
                         reset_behaviour_state(state.behaviour, state.entering),
                         draws.keys_of(_TURN_STREAM))


def step_machines(
    machines: CompiledStateMachines, inputs: ModuleInputs, state: MachineState,
    seeds: NDArray[np.uint64], robot_ids: IntArray, step: int, profile: ModuleProfile,
) -> tuple[FloatArray, MachineState]:
    """Advance every robot's PFSM by one control step.

    Args:
        machines: the compiled batch.
        inputs: (B, N) module inputs of this step.
        state: the state returned by the previous step, or `initial_machine_state`.
        seeds: (B,) uint64 episode seeds.
        robot_ids: (B, N) int64 robot ids (the key of every random draw).
        step: the control step.
        profile: the module profile.

    Returns:
        (B, N, 2) float64 [left, right] wheel speeds in m/s, and the new state.
    """
    draws = step_draws(seeds, robot_ids, step, MACHINE_STREAMS)
    return keyed_step_machines(machines, inputs, state, draws, profile)


def keyed_step_machines(
    machines: CompiledStateMachines, inputs: ModuleInputs, state: MachineState,
    draws: StepDraws, profile: ModuleProfile,
) -> tuple[FloatArray, MachineState]:
    """Return `step_machines` with this step's draws keyed already (`MACHINE_STREAMS`)."""
    call, current, entering = plan_step(machines, inputs, state, draws, profile)
    output = run_behaviour_call(call, inputs, profile)
    return output.wheel_speeds_m_s, MachineState(current, entering, output.state)


def plan_step(
    machines: CompiledStateMachines, inputs: ModuleInputs, state: MachineState,
    draws: StepDraws, profile: ModuleProfile,
) -> tuple[BehaviourCall, IntArray, BoolArray]:
    """Return a step but for its behaviours: their (B, N) call, the next states, the entries.

    The wheels and the behaviour state are the call's output (`run_behaviour_call`), which
    the caller may run together with other batches' calls.
    """
    fired, keys = _slot_outcomes(machines, inputs, state, draws, profile)
    chosen = choose_transition(fired, keys, axis=0)
    moves = chosen != NO_TRANSITION
    rows = _state_rows(machines, state.current)
    targets = np.take(machines.target, rows * machines.target.shape[-1] + np.maximum(chosen, 0))
    return behaviour_call(machines, state, draws), np.where(moves, targets, state.current), moves
