"""Graphviz DOT text for behaviour trees and state machines (for reading, not for parsing back).

Trees: one node per tree node (`n0` is the root, then breadth-first), control-flow nodes as boxes
labelled with the paper's symbols (?, ?*, ->, ->*, not), actions as rounded boxes, conditions
as ellipses; edges go from parent to child in child order. State machines: one node `s{i}` per
state (state 0 drawn double), one edge per transition labelled with its condition.
"""

from __future__ import annotations

from types import MappingProxyType

from maple_controller.modules.catalogue import Behaviour, Condition, module_spec
from maple_controller.software.behaviour_tree import (
    ActionNode,
    BehaviourTree,
    child_paths,
    ConditionNode,
    Node,
    node_type,
    NodeType,
)
from maple_controller.software.parameters import canonical_number, ParameterValues
from maple_controller.software.state_machine import StateMachine

CONTROL_SYMBOLS: MappingProxyType[NodeType, str] = MappingProxyType({
    NodeType.SELECTOR: '?', NodeType.SELECTOR_STAR: '?*', NodeType.SEQUENCE: '->',
    NodeType.SEQUENCE_STAR: '->*', NodeType.NEGATION: 'not',
})
"""The paper's symbol of each control-flow node type."""


def _quote(text: str) -> str:
    escaped = text.replace('\\', '\\\\').replace('"', '\\"').replace('\n', '\\n')
    return f'"{escaped}"'


def module_label(module: Behaviour | Condition, parameters: ParameterValues) -> str:
    """Return a module's name with one line per parameter below it, e.g. rwm=4."""
    lines = [module_spec(module).name]
    lines += [f'{name}={canonical_number(value)}' for name, value in parameters]
    return '\n'.join(lines)


def _tree_node_line(identifier: str, node: Node) -> str:
    if isinstance(node, ActionNode):
        label = module_label(node.behaviour, node.parameters)
        if node.success_probability:
            label += f'\nrho={canonical_number(node.success_probability)}'
        return f'  {identifier} [label={_quote(label)}, shape=box, style=rounded];'
    if isinstance(node, ConditionNode):
        label = module_label(node.condition, node.parameters)
        return f'  {identifier} [label={_quote(label)}, shape=ellipse];'
    return f'  {identifier} [label={_quote(CONTROL_SYMBOLS[node_type(node)])}, shape=box];'


def tree_to_dot(tree: BehaviourTree, name: str = 'behaviour_tree') -> str:
    """Return a DOT digraph of a tree.

    Args:
        tree: any well-formed tree.
        name: the graph's name (a DOT identifier).

    Returns:
        The DOT text, one statement per line.
    """
    lines = [f'digraph {name} {{', '  node [fontname="Helvetica"];']
    edges = []
    pending = [('n0', 'root', tree.root)]
    count = 1
    while pending:
        identifier, path, node = pending.pop(0)
        lines.append(_tree_node_line(identifier, node))
        for child_path, child in child_paths(node, path):
            child_id = f'n{count}'
            count += 1
            edges.append(f'  {identifier} -> {child_id};')
            pending.append((child_id, child_path, child))
    return '\n'.join([*lines, *edges, '}']) + '\n'


def state_machine_to_dot(machine: StateMachine, name: str = 'state_machine') -> str:
    """Return a DOT digraph of a state machine.

    Args:
        machine: the state machine.
        name: the graph's name (a DOT identifier).

    Returns:
        The DOT text, one statement per line.
    """
    lines = [f'digraph {name} {{', '  node [fontname="Helvetica"];']
    for index, state in enumerate(machine.states):
        label = f'{index}: ' + module_label(state.behaviour, state.parameters)
        shape = 'doublecircle' if index == 0 else 'circle'
        lines.append(f'  s{index} [label={_quote(label)}, shape={shape}];')
    for index, state in enumerate(machine.states):
        for edge in state.transitions:
            label = module_label(edge.condition, edge.parameters)
            lines.append(f'  s{index} -> s{edge.target} [label={_quote(label)}];')
    return '\n'.join([*lines, '}']) + '\n'
