"""Chocolate's probabilistic finite-state machines as values, with validation.

Execution (docs/reference-model.md, "Architectures"): the machine starts in state 0. On the
step a state is entered its behaviour runs and no transition is tested; on later steps the
behaviour runs, then the state's transitions are tested in a random order and the first that
fires moves the machine to its target, whose behaviour starts on the next step.
"""

from __future__ import annotations

from dataclasses import dataclass

from maple_controller.modules.catalogue import Behaviour, Condition
from maple_controller.software.parameters import (
    LocatedError,
    parameter_values,
    ParameterValues,
    SoftwareError,
)

MAX_STATES = 4
MAX_TRANSITIONS = 4
"""Chocolate's limits: 1-4 states, 1-4 outgoing transitions per state (paper, Chocolate)."""


class StateMachineError(LocatedError):
    """A malformed state machine. Names the state or transition at fault."""


@dataclass(frozen=True)
class Transition:
    """An outgoing edge: fires when its condition does.

    Attributes:
        condition: the condition.
        parameters: its parameter values (a mapping is accepted and stored in catalogue order).
        target: index of the state it leads to (never the state it leaves).

    Raises:
        SoftwareError: naming the condition and the parameter at fault.
    """

    condition: Condition
    parameters: ParameterValues
    target: int

    def __post_init__(self) -> None:
        """Check the condition and its parameters against the catalogue."""
        if not isinstance(self.condition, Condition):
            raise SoftwareError(f'expected a Condition, got {self.condition!r}')
        object.__setattr__(self, 'parameters', parameter_values(self.condition, self.parameters))


@dataclass(frozen=True)
class State:
    """A state: an instance of a behaviour and its outgoing transitions.

    Attributes:
        behaviour: the behaviour run while in this state.
        parameters: its parameter values (a mapping is accepted and stored in catalogue order).
        transitions: the outgoing transitions, in their AutoMoDe order.

    Raises:
        SoftwareError: naming the behaviour and the parameter at fault.
    """

    behaviour: Behaviour
    parameters: ParameterValues
    transitions: tuple[Transition, ...] = ()

    def __post_init__(self) -> None:
        """Check the behaviour and its parameters against the catalogue."""
        if not isinstance(self.behaviour, Behaviour):
            raise SoftwareError(f'expected a Behaviour, got {self.behaviour!r}')
        object.__setattr__(self, 'parameters', parameter_values(self.behaviour, self.parameters))


@dataclass(frozen=True)
class StateMachine:
    """A Chocolate PFSM: 1-4 states, state 0 initial.

    With one state there are no transitions (the grammar has none); with more,
    each state has at most 4 transitions, each to another state. Chocolate's grammar gives
    every state 1-4, but the reference builder also reads a state without `--n{i}` as one
    with no transitions, which the machine never leaves (the paper's aggregation dummy).

    Attributes:
        states: the states, state 0 first.

    Raises:
        StateMachineError: naming the state or transition at fault, e.g.
            'states[1].transitions[0].target: expected another state in 0-2, got 1'.
    """

    states: tuple[State, ...]

    def __post_init__(self) -> None:
        """Check the counts and the targets."""
        if not isinstance(self.states, tuple) or not 1 <= len(self.states) <= MAX_STATES:
            raise StateMachineError('states', f'expected 1-{MAX_STATES} states, got '
                                    f'{len(self.states) if isinstance(self.states, tuple) else 0}')
        for index, state in enumerate(self.states):
            _check_state(state, index, len(self.states))


def _check_state(state: State, index: int, num_states: int) -> None:
    path = f'states[{index}]'
    if not isinstance(state, State):
        raise StateMachineError(path, f'expected a State, got {state!r}')
    if not isinstance(state.transitions, tuple):
        raise StateMachineError(f'{path}.transitions', 'expected a tuple of transitions')
    count = len(state.transitions)
    if num_states == 1 and count:
        raise StateMachineError(f'{path}.transitions', f'a single state has no transitions, '
                                f'got {count}')
    if count > MAX_TRANSITIONS:
        raise StateMachineError(f'{path}.transitions', f'expected 0-{MAX_TRANSITIONS} '
                                f'transitions, got {count}')
    for number, transition in enumerate(state.transitions):
        _check_transition(transition, f'{path}.transitions[{number}]', index, num_states)


def _check_transition(transition: Transition, path: str, source: int, num_states: int) -> None:
    if not isinstance(transition, Transition):
        raise StateMachineError(path, f'expected a Transition, got {transition!r}')
    target = transition.target
    valid = (isinstance(target, int) and not isinstance(target, bool)
             and 0 <= target < num_states and target != source)
    if not valid:
        raise StateMachineError(f'{path}.target', f'expected another state in 0-{num_states - 1} '
                                f'(not {source}), got {target!r}')


def target_code(source: int, target: int) -> int:
    """Return the AutoMoDe code of a transition target: its index among the other states.

    The reference counts the states excluding the source, in increasing order.
    """
    return target if target < source else target - 1


def target_from_code(source: int, code: int) -> int:
    """Return the state index that target code `code` of a transition from `source` means."""
    return code if code < source else code + 1

