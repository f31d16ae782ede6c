"""Which executor runs each kind of control software: one sub-package of `execution` per kind."""

from __future__ import annotations

from collections.abc import Callable, Sequence

from maple_controller.execution.executor import Executor
from maple_controller.execution.networks.compile import compile_networks
from maple_controller.execution.networks.step import NetworkExecutor
from maple_controller.execution.state_machines.compile import compile_state_machines
from maple_controller.execution.state_machines.step import StateMachineExecutor
from maple_controller.execution.tables import CompileError
from maple_controller.execution.trees.tick import tree_executor
from maple_controller.software import ControlSoftware
from maple_controller.software.behaviour_tree import BehaviourTree
from maple_controller.software.neural_network import NeuralNetwork
from maple_controller.software.state_machine import StateMachine


def _state_machine_executor(machines: Sequence[StateMachine]) -> Executor:
    return StateMachineExecutor(compile_state_machines(machines))


def _network_executor(networks: Sequence[NeuralNetwork]) -> Executor:
    return NetworkExecutor(compile_networks(networks))


_EXECUTORS: tuple[tuple[type, Callable[..., Executor]], ...] = (
    (BehaviourTree, tree_executor),
    (StateMachine, _state_machine_executor),
    (NeuralNetwork, _network_executor),
)

SOFTWARE_KINDS: tuple[type, ...] = tuple(kind for kind, _ in _EXECUTORS)
"""The kinds of control software an executor exists for."""


def executor_for(software: Sequence[ControlSoftware]) -> Executor:
    """Compile a batch of control software, one per episode, all of one kind, for its executor.

    Args:
        software: B trees, B state machines or B networks.

    Returns:
        The executor of that kind holding the compiled batch.

    Raises:
        CompileError: if the batch is empty, holds something that is not control software,
            or mixes kinds (naming the first episode whose kind differs from episode 0's).
    """
    batch = list(software)
    if not batch:
        raise CompileError('software: expected at least one control software, got none')
    for kind, make_executor in _EXECUTORS:
        if isinstance(batch[0], kind):
            for episode, item in enumerate(batch):
                if not isinstance(item, kind):
                    raise CompileError(
                        f'software[{episode}]: expected {kind.__name__} like software[0] '
                        f'(one kind per batch), got {type(item).__name__}')
            return make_executor(batch)
    raise CompileError(f'software[0]: expected control software, got {batch[0]!r}')
