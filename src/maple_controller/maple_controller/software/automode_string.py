"""Parse and print the AutoMoDe command-line strings of control software.

The formats are in docs/reference-model.md, "Strings".


- Chocolate: `[--fsm-config] --nstates N --s0 B [--rwm0 R] --n0 M --n0x0 K --c0x0 C ...`.
  A transition target K indexes the states other than the source, so it must be at most
  N - 2, as the reference requires.
- Maple and general trees: `[--bt-config] --nroot T --nchildroot K --n0 T ...`, in
  pre-order; a negation decorator is written like a control-flow node with one child
  (`--n{id} 4 --nchild{id} 1`). The 2018 form `--rootnode 0 --nchildsroot K --n{i} 0
  --nc{i} k --c{i}x{j} C ... --a{i} B ...` is read and converted but never printed.
- EvoStick (no reference string exists; defined here): `[--nn-config] --ninputs 24
  --noutputs 2 --weights w0 ... w49`, weights in `NeuralNetwork.weights` order.

Tokens must come in the order printed here, which is the order of the irace grammars.
Numbers are printed by `canonical_number`, so printing a parsed canonical string
gives the same string. Errors name the token (0-based index and text) and what was expected.
"""

from __future__ import annotations

from types import MappingProxyType

from maple_controller.modules.catalogue import (
    Behaviour,
    Condition,
    module_spec,
    Parameter,
    ParameterType,
)
from maple_controller.software import ControlSoftware
from maple_controller.software.behaviour_tree import (
    ActionNode,
    BehaviourTree,
    Composite,
    COMPOSITES,
    ConditionNode,
    MAX_TREE_DEPTH,
    Negation,
    Node,
    node_type,
    NodeType,
    Selector,
    SequenceStar,
)
from maple_controller.software.neural_network import (
    NeuralNetwork,
    NUM_INPUTS,
    NUM_OUTPUTS,
    NUM_WEIGHTS,
    weight_problem,
)
from maple_controller.software.parameters import (
    canonical_number,
    describe_domain,
    ParameterValues,
    parse_number,
    SoftwareError,
)
from maple_controller.software.state_machine import (
    MAX_STATES,
    MAX_TRANSITIONS,
    State,
    StateMachine,
    target_code,
    target_from_code,
    Transition,
)
from maple_controller.user_input import excerpt

FSM_SWITCH = '--fsm-config'
BT_SWITCH = '--bt-config'
NN_SWITCH = '--nn-config'
MAX_CHILDREN = 9
"""Node ids are digit strings (child j of node `ab` is `abj`), so a node has at most 9 children."""
_SUCCESS_PROBABILITY = Parameter('p', 'rho', ParameterType.REAL, 0.0, 1.0)


class AutomodeStringError(SoftwareError):
    """An invalid AutoMoDe string.

    Attributes:
        index: 0-based index of the token at fault (the token count at the end of the string).
        token: its text, or None at the end of the string.
        expected: what was expected there.
    """

    def __init__(self, index: int, token: str | None, expected: str) -> None:
        self.index, self.token, self.expected = index, token, expected
        where = '(end of string)' if token is None else excerpt(token)
        super().__init__(f'token {index} {where}: expected {expected}')


class _Reader:
    """Reads the tokens of one string in order; raises naming the token at fault."""

    def __init__(self, tokens: tuple[str, ...]) -> None:
        self.tokens = tokens
        self.position = 0

    def fail(self, expected: str, index: int | None = None) -> AutomodeStringError:
        index = self.position if index is None else index
        token = self.tokens[index] if index < len(self.tokens) else None
        return AutomodeStringError(index, token, expected)

    def peek(self) -> str | None:
        return self.tokens[self.position] if self.position < len(self.tokens) else None

    def take(self, expected: str) -> tuple[int, str]:
        if self.peek() is None:
            raise self.fail(expected)
        self.position += 1
        return self.position - 1, self.tokens[self.position - 1]

    def switch(self, switch: str, what: str) -> None:
        if self.peek() != switch:
            raise self.fail(f'{switch} ({what})')
        self.position += 1

    def integer(self, switch: str, what: str, low: int, high: int) -> int:
        self.switch(switch, what)
        return self.integer_value(f'{what}, an integer in {low}-{high}', low, high)

    def integer_value(self, expected: str, low: int, high: int) -> int:
        index, text = self.take(expected)
        value = parse_number(text, integer=True)
        if value is None or not low <= value <= high:
            raise self.fail(expected, index)
        return int(value)

    def parameter(self, switch: str, what: str, parameter: Parameter) -> float:
        self.switch(switch, what)
        expected = f'{what}, {describe_domain(parameter)}'
        index, text = self.take(expected)
        value = parse_number(text, parameter.kind is ParameterType.INTEGER)
        if value is None or not parameter.contains(value):
            raise self.fail(expected, index)
        return value

    def finish(self) -> None:
        if self.peek() is not None:
            raise self.fail('end of string')


def _tokens(text: str, switch: str) -> _Reader:
    reader = _Reader(tuple(text.split()))
    if reader.peek() == switch:
        reader.position += 1
    return reader


def _read_parameters(reader: _Reader, module: Behaviour | Condition,
                     suffix: str) -> ParameterValues:
    spec = module_spec(module)
    return tuple((p.name, reader.parameter(f'--{p.name}{suffix}', f'{spec.name} {p.name}', p))
                 for p in spec.parameters)


def _read_behaviour(reader: _Reader, switch: str, suffix: str) -> tuple[Behaviour,
                                                                         ParameterValues]:
    behaviour = Behaviour(reader.integer(switch, 'behaviour code', 0, len(Behaviour) - 1))
    return behaviour, _read_parameters(reader, behaviour, suffix)


def _read_condition(reader: _Reader, switch: str, suffix: str) -> tuple[Condition,
                                                                         ParameterValues]:
    condition = Condition(reader.integer(switch, 'condition code', 0, len(Condition) - 1))
    return condition, _read_parameters(reader, condition, suffix)


def _format_parameters(values: ParameterValues, suffix: str) -> list[str]:
    return [f'--{name}{suffix} {canonical_number(value)}' for name, value in values]


# Chocolate ----------------------------------------------------------------------------------

def parse_state_machine(text: str) -> StateMachine:
    """Parse a Chocolate string, with or without its leading `--fsm-config`.

    Args:
        text: whitespace-separated tokens.

    Returns:
        The state machine.

    Raises:
        AutomodeStringError: naming the token at fault and what was expected there.
    """
    reader = _tokens(text, FSM_SWITCH)
    count = reader.integer('--nstates', 'number of states', 1, MAX_STATES)
    states = tuple(_read_state(reader, index, count) for index in range(count))
    reader.finish()
    return StateMachine(states)


def _read_state(reader: _Reader, index: int, count: int) -> State:
    behaviour, parameters = _read_behaviour(reader, f'--s{index}', str(index))
    if count == 1 or reader.peek() != f'--n{index}':
        return State(behaviour, parameters, ())  # no `--n{i}`: no transitions, as AM reads it
    edges = reader.integer(f'--n{index}', f'number of transitions of state {index}', 1,
                           MAX_TRANSITIONS)
    return State(behaviour, parameters,
                 tuple(_read_transition(reader, index, j, count) for j in range(edges)))


def _read_transition(reader: _Reader, source: int, number: int, count: int) -> Transition:
    suffix = f'{source}x{number}'
    code = reader.integer(f'--n{suffix}', f'target of transition {suffix} (an index among the '
                          f'other states, at most N-2)', 0, count - 2)
    condition, parameters = _read_condition(reader, f'--c{suffix}', suffix)
    return Transition(condition, parameters, target_from_code(source, code))


def format_state_machine(machine: StateMachine, with_switch: bool = True) -> str:
    """Print a state machine as its canonical Chocolate string.

    Args:
        machine: the state machine.
        with_switch: start with `--fsm-config`.

    Returns:
        The string; `parse_state_machine` gives `machine` back.
    """
    words = [FSM_SWITCH] if with_switch else []
    words.append(f'--nstates {len(machine.states)}')
    for index, state in enumerate(machine.states):
        words.append(f'--s{index} {int(state.behaviour)}')
        words += _format_parameters(state.parameters, str(index))
        if state.transitions:
            words.append(f'--n{index} {len(state.transitions)}')
        for number, edge in enumerate(state.transitions):
            suffix = f'{index}x{number}'
            words.append(f'--n{suffix} {target_code(index, edge.target)}')
            words.append(f'--c{suffix} {int(edge.condition)}')
            words += _format_parameters(edge.parameters, suffix)
    return ' '.join(words)


# Behaviour trees ----------------------------------------------------------------------------

def parse_behaviour_tree(text: str) -> BehaviourTree:
    """Parse a tree string (`--nroot` form, or the 2018 `--rootnode` form), `--bt-config` optional.

    Args:
        text: whitespace-separated tokens.

    Returns:
        The well-formed tree; check its architecture with `behaviour_tree.validate`.

    Raises:
        AutomodeStringError: naming the token at fault and what was expected there.
    """
    reader = _tokens(text, BT_SWITCH)
    if reader.peek() == '--rootnode':
        tree = _read_old_tree(reader)
    else:
        code = reader.integer('--nroot', 'root node type (control-flow)', 0, NodeType.NEGATION)
        tree = BehaviourTree(_read_control(reader, NodeType(code), '', 'root'))
    reader.finish()
    return tree


def _read_control(reader: _Reader, kind: NodeType, node_id: str, name: str) -> Node:
    switch = '--nchildroot' if node_id == '' else f'--nchild{node_id}'
    if kind is NodeType.NEGATION:
        reader.integer(switch, f'number of children of {name}, a negation', 1, 1)
        return Negation(_read_node(reader, f'{node_id}0'))
    count = reader.integer(switch, f'number of children of {name}', 1, MAX_CHILDREN)
    children = tuple(_read_node(reader, f'{node_id}{j}') for j in range(count))
    return COMPOSITES[kind](children)


def _read_node(reader: _Reader, node_id: str) -> Node:
    if len(node_id) > MAX_TREE_DEPTH:
        raise reader.fail(f'a tree at most {MAX_TREE_DEPTH} levels deep')
    kind = NodeType(reader.integer(f'--n{node_id}', f'type of node {node_id}', 0,
                                   len(NodeType) - 1))
    if kind is NodeType.ACTION:
        behaviour, parameters = _read_behaviour(reader, f'--a{node_id}', node_id)
        rho = reader.parameter(f'--p{node_id}', f'success probability of action {node_id}',
                               _SUCCESS_PROBABILITY)
        return ActionNode(behaviour, parameters, rho)
    if kind is NodeType.CONDITION:
        return ConditionNode(*_read_condition(reader, f'--c{node_id}', node_id))
    return _read_control(reader, kind, node_id, f'node {node_id}')


def _read_old_tree(reader: _Reader) -> BehaviourTree:
    reader.integer('--rootnode', 'root node type, 0 (sequence*) in the 2018 format', 0, 0)
    count = reader.integer('--nchildsroot', 'number of root children', 1, 4)
    return BehaviourTree(SequenceStar(tuple(_read_old_branch(reader, str(i))
                                            for i in range(count))))


def _read_old_branch(reader: _Reader, index: str) -> Node:
    reader.integer(f'--n{index}', f'type of node {index}, 0 (selector) in the 2018 format', 0, 0)
    count = reader.integer(f'--nc{index}', f'number of conditions of node {index}', 1, 2)
    conditions = tuple(ConditionNode(*_read_condition(reader, f'--c{index}x{j}', f'{index}x{j}'))
                       for j in range(count))
    behaviour, parameters = _read_behaviour(reader, f'--a{index}', index)
    return Selector((*conditions, ActionNode(behaviour, parameters, 0.0)))


def format_behaviour_tree(tree: BehaviourTree, with_switch: bool = True) -> str:
    """Print a tree as its canonical `--nroot` string.

    Args:
        tree: a tree whose root is a control-flow node or a negation.
        with_switch: start with `--bt-config`.

    Returns:
        The string; `parse_behaviour_tree` gives `tree` back.

    Raises:
        SoftwareError: if the root is a leaf or a node has more than 9 children, which the
            string cannot express.
    """
    if isinstance(tree.root, (ActionNode, ConditionNode)):
        raise SoftwareError('root: the AutoMoDe string needs a control-flow root, got a leaf')
    words = [BT_SWITCH] if with_switch else []
    words.append(f'--nroot {int(node_type(tree.root))}')
    words += _format_children(tree.root, '', 'root')
    return ' '.join(words)


def _format_children(node: Composite | Negation, node_id: str, path: str) -> list[str]:
    children = (node.child,) if isinstance(node, Negation) else node.children
    if len(children) > MAX_CHILDREN:
        raise SoftwareError(f'{path}: the AutoMoDe string allows at most {MAX_CHILDREN} '
                            f'children, got {len(children)}')
    words = [f'--nchildroot {len(children)}' if node_id == ''
             else f'--nchild{node_id} {len(children)}']
    for j, child in enumerate(children):
        child_path = f'{path}.child' if isinstance(node, Negation) else f'{path}.children[{j}]'
        words += _format_node(child, f'{node_id}{j}', child_path)
    return words


def _format_node(node: Node, node_id: str, path: str) -> list[str]:
    words = [f'--n{node_id} {int(node_type(node))}']
    if isinstance(node, ActionNode):
        words.append(f'--a{node_id} {int(node.behaviour)}')
        words += _format_parameters(node.parameters, node_id)
        words.append(f'--p{node_id} {canonical_number(node.success_probability)}')
        return words
    if isinstance(node, ConditionNode):
        words.append(f'--c{node_id} {int(node.condition)}')
        return words + _format_parameters(node.parameters, node_id)
    return words + _format_children(node, node_id, path)


# EvoStick -----------------------------------------------------------------------------------

def parse_neural_network(text: str) -> NeuralNetwork:
    """Parse an EvoStick string, with or without its leading `--nn-config`.

    Raises:
        AutomodeStringError: naming the token at fault and what was expected there.
    """
    reader = _tokens(text, NN_SWITCH)
    reader.integer('--ninputs', 'number of inputs', NUM_INPUTS, NUM_INPUTS)
    reader.integer('--noutputs', 'number of outputs', NUM_OUTPUTS, NUM_OUTPUTS)
    reader.switch('--weights', f'then the {NUM_WEIGHTS} weights')
    weights = []
    for number in range(NUM_WEIGHTS):
        index, text = reader.take(f'weight {number}, a real in [-5, 5]')
        value = parse_number(text, integer=False)
        if value is None or weight_problem(value):
            raise reader.fail(f'weight {number}, a real in [-5, 5]', index)
        weights.append(value)
    reader.finish()
    return NeuralNetwork(tuple(weights))


def format_neural_network(network: NeuralNetwork, with_switch: bool = True) -> str:
    """Print a network as its canonical EvoStick string (`with_switch`: lead with --nn-config)."""
    words = [NN_SWITCH] if with_switch else []
    words += [f'--ninputs {NUM_INPUTS} --noutputs {NUM_OUTPUTS} --weights']
    words += [canonical_number(weight) for weight in network.weights]
    return ' '.join(words)


# Any software -------------------------------------------------------------------------------

_PARSERS = MappingProxyType({
    FSM_SWITCH: parse_state_machine, '--nstates': parse_state_machine,
    BT_SWITCH: parse_behaviour_tree, '--nroot': parse_behaviour_tree,
    '--rootnode': parse_behaviour_tree,
    NN_SWITCH: parse_neural_network, '--ninputs': parse_neural_network,
})


def parse_software(text: str) -> ControlSoftware:
    """Parse any control software string; its first token says which kind it is.

    Args:
        text: a Chocolate, tree or EvoStick string, with or without its `--*-config` switch.

    Returns:
        The state machine, tree or network.

    Raises:
        AutomodeStringError: naming the token at fault and what was expected there.
    """
    tokens = text.split()
    first = tokens[0] if tokens else None
    if first not in _PARSERS:
        raise AutomodeStringError(0, first, f'one of {", ".join(_PARSERS)}')
    return _PARSERS[first](text)


def format_software(software: ControlSoftware, with_switch: bool = True) -> str:
    """Print any control software as its canonical string (see the module docstring).

    Raises:
        SoftwareError: if the software is of no known kind or cannot be written (see
            `format_behaviour_tree`).
    """
    if isinstance(software, StateMachine):
        return format_state_machine(software, with_switch)
    if isinstance(software, BehaviourTree):
        return format_behaviour_tree(software, with_switch)
    if isinstance(software, NeuralNetwork):
        return format_neural_network(software, with_switch)
    raise SoftwareError(f'expected control software, got {excerpt(software)}')
