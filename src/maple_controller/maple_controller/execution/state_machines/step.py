"""Vectorised step of compiled Chocolate PFSMs over (B, N) robots.

The semantics are in docs/reference-model.md, "Architectures".

Each step: the current state's behaviour runs (reset first on the step the state is
entered); on a step that is not an entry step the state's transitions are tested in a
random order and the first that fires moves the robot, whose new state's behaviour starts on
the next step. The order is a keyed permutation: transition slot t gets the key
`uniform(seed, Stream.TRANSITION_ORDER, robot, step, t)` and the slots are tested in
increasing key order, so "first true in that order" is "the true
transition with the smallest key". Every transition slot of every robot's
current state is evaluated in one table-driven pass (each by its own condition code), with
draw slot state * 4 + transition; a transition after the first true one, or of a robot
that does not test this step, is evaluated too, but its keyed draw cannot change anything.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from maple_controller.execution.executor import CompiledExecutor, keyed, ran, StepPlan
from maple_controller.execution.state_machines.compile import CompiledStateMachines
from maple_controller.execution.tables import IntArray
from maple_controller.input_processing import ModuleInputs
from maple_controller.modules.behaviours import (
    BehaviourCall,
    BehaviourState,
    initial_behaviour_state,
    reset_behaviour_state,
)
from maple_controller.modules.catalogue import ModuleProfile
from maple_controller.modules.conditions import condition_probability
from maple_controller.randomness import StepDraws, Stream, uniform_from_step_keys
from maple_controller.reference_model import SensorReadings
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






def _slot_outcomes(
    machines: CompiledStateMachines, inputs: ModuleInputs, state: MachineState,
    draws: StepDraws, profile: ModuleProfile,
) -> tuple[BoolArray, FloatArray]:
    """Evaluate the current state's transitions of every robot that tests them this step.

    Every transition slot of every robot's current state is evaluated in one table-driven
    pass (each by its own condition code); only the tested ones keep their outcome and key.

    Returns:
        (fired, keys), slot-major: (T, B, N) bool, the transition fired (False on entry
        steps and for absent transitions), and (T, B, N) float64 order keys (inf where not
        tested).
    """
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




def behaviour_call(machines: CompiledStateMachines, state: MachineState,
                   draws: StepDraws) -> BehaviourCall:
    """Return the (B, N) call of every robot's current behaviour (reset on entry steps)."""
    rows = _state_rows(machines, state.current)
    return BehaviourCall(np.take(machines.behaviour, rows), np.take(machines.parameter, rows),
                         reset_behaviour_state(state.behaviour, state.entering),
                         draws.keys_of(_TURN_STREAM))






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


@dataclass(frozen=True, eq=False)
class StateMachineExecutor(CompiledExecutor[CompiledStateMachines]):
    """The PFSM step behind the `Executor` protocol."""

    streams: ClassVar[tuple[Stream, ...]] = MACHINE_STREAMS
    reads_sensors: ClassVar[bool] = False

    def initial_state(self, num_robots: int) -> MachineState:
        """Return `initial_machine_state` of the batch."""
        return initial_machine_state(self.compiled, num_robots)

    def plan(self, readings: SensorReadings | None, inputs: ModuleInputs, state: MachineState,
             draws: StepDraws | None, profile: ModuleProfile) -> StepPlan:
        """Plan one step (`plan_step`); see `Executor.plan`."""
        call, current, entering = plan_step(self.compiled, inputs, state, keyed(draws),
                                            profile)
        return StepPlan(call, lambda output: (
            ran(output).wheel_speeds_m_s, MachineState(current, entering, ran(output).state)))
