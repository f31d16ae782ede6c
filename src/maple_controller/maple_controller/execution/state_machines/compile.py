"""Compile Chocolate PFSMs, one per episode, into state and transition tables."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from maple_controller.execution.tables import (
    behaviour_parameter,
    frozen_table,
    IntArray,
    module_parameter,
    NO_MODULE,
)
from maple_controller.software.state_machine import State, StateMachine
from maple_controller.validation import FloatArray


@dataclass(frozen=True, eq=False)
class CompiledStateMachines:
    """A batch of PFSMs as state and transition tables (S states, T transitions, padded).

    Attributes:
        behaviour: (B, S) int64 behaviour code of each state (`NO_MODULE` for padding).
        parameter: (B, S) float64 its parameter (rwm, att or rep), 0 if it has none.
        num_transitions: (B, S) int64 outgoing transitions of each state.
        condition: (B, S, T) int64 condition code of each transition (`NO_MODULE` if absent).
        p: (B, S, T) float64 parameter p of each transition's condition.
        w: (B, S, T) float64 parameter w of each transition's condition.
        target: (B, S, T) int64 state index each transition leads to (0 if absent).
    """

    behaviour: IntArray
    parameter: FloatArray
    num_transitions: IntArray
    condition: IntArray
    p: FloatArray
    w: FloatArray
    target: IntArray

    @property
    def num_episodes(self) -> int:
        """B."""
        return int(self.behaviour.shape[0])


def _fill_state(tables: dict[str, NDArray], episode: int, index: int, state: State) -> None:
    tables['behaviour'][episode, index] = int(state.behaviour)
    tables['parameter'][episode, index] = behaviour_parameter(state.behaviour, state.parameters)
    tables['num_transitions'][episode, index] = len(state.transitions)
    for number, transition in enumerate(state.transitions):
        slot = (episode, index, number)
        tables['condition'][slot] = int(transition.condition)
        tables['p'][slot] = module_parameter(transition.parameters, 'p')
        tables['w'][slot] = module_parameter(transition.parameters, 'w')
        tables['target'][slot] = transition.target


def compile_state_machines(machines: Sequence[StateMachine]) -> CompiledStateMachines:
    """Compile PFSMs, one per episode, into state and transition tables.

    Args:
        machines: B state machines.

    Returns:
        The batch's `CompiledStateMachines`.
    """
    num_states = max(len(machine.states) for machine in machines)
    num_slots = max([len(s.transitions) for m in machines for s in m.states] + [1])
    states_shape, slots_shape = (len(machines), num_states), (len(machines), num_states, num_slots)
    tables: dict[str, NDArray] = {
        'behaviour': np.full(states_shape, NO_MODULE, dtype=np.int64),
        'parameter': np.zeros(states_shape),
        'num_transitions': np.zeros(states_shape, dtype=np.int64),
        'condition': np.full(slots_shape, NO_MODULE, dtype=np.int64),
        'p': np.zeros(slots_shape), 'w': np.zeros(slots_shape),
        'target': np.zeros(slots_shape, dtype=np.int64),
    }
    for episode, machine in enumerate(machines):
        for index, state in enumerate(machine.states):
            _fill_state(tables, episode, index, state)
    return CompiledStateMachines(**{name: frozen_table(table) for name, table in tables.items()})
