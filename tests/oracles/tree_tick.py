"""The reference interpreter of one behaviour-tree tick (facts a.3), for tick tables and checks.

The vectorised executor is the fast path; this one is written for clarity. It is pure: the
memory of the memory nodes goes in and comes out, and leaves are decided by a callback.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from maple_controller.software.behaviour_tree import (
    ActionNode,
    BehaviourTree,
    Composite,
    ConditionNode,
    Leaf,
    Negation,
    Node,
    NodeStatus,
    SelectorStar,
    Sequence,
    SequenceStar,
)

LeafOutcome = Callable[[str, Leaf], bool]
"""Decides a leaf at its path: a condition fires, or an action with rho > 0 succeeds."""


@dataclass(frozen=True)
class TickResult:
    """What one tick did.

    Attributes:
        status: the root's status; SUCCESS or FAILURE means the robot stops this step.
        memory: the running-child index of each memory node, by path (absent means 0).
        actions: paths of the actions ticked, in order; the last one drives the wheels.
    """

    status: NodeStatus
    memory: Mapping[str, int]
    actions: tuple[str, ...]


@dataclass
class _Tick:
    outcome: LeafOutcome
    memory: dict[str, int]
    actions: list[str] = field(default_factory=list)


def tick(tree: BehaviourTree, memory: Mapping[str, int], outcome: LeafOutcome) -> TickResult:
    """Tick `tree` once.

    Args:
        tree: the tree.
        memory: the previous tick's `TickResult.memory` (empty at the start of an episode).
        outcome: called once for each condition ticked, and for each action ticked whose
            success probability is > 0; an action with rho = 0 returns RUNNING without asking.

    Returns:
        The root's status, the new memory and the actions ticked.
    """
    state = _Tick(outcome, dict(memory))
    status = _tick(tree.root, 'root', state)
    memory_out = {path: index for path, index in state.memory.items() if index}
    return TickResult(status, MappingProxyType(memory_out), tuple(state.actions))


def _tick(node: Node, path: str, state: _Tick) -> NodeStatus:
    if isinstance(node, ActionNode):
        state.actions.append(path)
        succeeded = node.success_probability > 0.0 and state.outcome(path, node)
        return NodeStatus.SUCCESS if succeeded else NodeStatus.RUNNING
    if isinstance(node, ConditionNode):
        return NodeStatus.SUCCESS if state.outcome(path, node) else NodeStatus.FAILURE
    if isinstance(node, Negation):
        return _invert(_tick(node.child, f'{path}.child', state))
    return _tick_composite(node, path, state)


def _invert(status: NodeStatus) -> NodeStatus:
    if status is NodeStatus.RUNNING:
        return status
    return NodeStatus.FAILURE if status is NodeStatus.SUCCESS else NodeStatus.SUCCESS


def _tick_composite(node: Composite, path: str, state: _Tick) -> NodeStatus:
    carry_on = (NodeStatus.SUCCESS if isinstance(node, (Sequence, SequenceStar))
                else NodeStatus.FAILURE)
    remembers = isinstance(node, (SequenceStar, SelectorStar))
    start = state.memory.get(path, 0) if remembers else 0
    for index in range(start, len(node.children)):
        status = _tick(node.children[index], f'{path}.children[{index}]', state)
        if status is not carry_on:
            if remembers:
                state.memory[path] = index if status is NodeStatus.RUNNING else 0
            return status
    if remembers:
        state.memory[path] = 0
    return carry_on
