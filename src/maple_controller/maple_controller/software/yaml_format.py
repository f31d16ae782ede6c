"""Control software to and from plain YAML-able dicts, strictly checked, with field-named errors.

The dicts hold only str, int, float, list and dict, so `yaml.safe_dump` writes them and
`yaml.safe_load` reads them back. Every key is required and no other key is allowed:

    type: behaviour_tree                  type: state_machine
    root:                                 states:
      node: sequence_star                   - behaviour: exploration
      children:                               parameters: {rwm: 4}
        - node: selector                      transitions:
          children:                             - condition: black_floor
            - node: condition                     parameters: {p: 0.57}
              condition: black_floor              target: 1
              parameters: {p: 0.5}
            - node: action                type: neural_network
              behaviour: stop             weights: [50 reals in [-5, 5]]
              parameters: {}
              success_probability: 0

Nodes are `selector`, `selector_star`, `sequence`, `sequence_star` (with `children`),
`negation` (with `child`), `action` and `condition`. Modules and parameters are named as in
the catalogue; integer parameters need YAML integers.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType

from maple_controller.modules.catalogue import (
    Behaviour,
    BEHAVIOUR_ENTRIES,
    Condition,
    CONDITION_ENTRIES,
    module_spec,
    ParameterType,
)
from maple_controller.software import ControlSoftware
from maple_controller.software.behaviour_tree import (
    ActionNode,
    BehaviourTree,
    COMPOSITES,
    ConditionNode,
    Negation,
    Node,
    node_type,
    NodeType,
)
from maple_controller.software.neural_network import NeuralNetwork, NUM_WEIGHTS, weight_problem
from maple_controller.software.parameters import (
    LocatedError,
    parameter_problem,
    ParameterValues,
    SoftwareError,
)
from maple_controller.software.state_machine import State, StateMachine, Transition
from maple_controller.user_input import excerpt

YamlDict = dict[str, object]
"""A YAML mapping as `yaml.safe_load` returns it."""

SOFTWARE_TYPES = ('behaviour_tree', 'state_machine', 'neural_network')
_NODE_NAMES = MappingProxyType({kind.name.lower(): kind for kind in NodeType})


class YamlFormatError(LocatedError):
    """An invalid software dict; `path` is the field at fault, e.g. `states[1].transitions[0]`."""


# Writing ------------------------------------------------------------------------------------

def to_yaml_dict(software: ControlSoftware) -> YamlDict:
    """Return the plain dict of any control software (see the module docstring).

    Raises:
        SoftwareError: if `software` is of no known kind.
    """
    if isinstance(software, BehaviourTree):
        return {'type': 'behaviour_tree', 'root': _node_dict(software.root)}
    if isinstance(software, StateMachine):
        return {'type': 'state_machine', 'states': [_state_dict(s) for s in software.states]}
    if isinstance(software, NeuralNetwork):
        return {'type': 'neural_network', 'weights': list(software.weights)}
    raise SoftwareError(f'expected control software, got {excerpt(software)}')


def _parameters_dict(module: Behaviour | Condition, values: ParameterValues) -> YamlDict:
    spec = module_spec(module)
    return {name: int(value) if spec.parameter(name).kind is ParameterType.INTEGER else value
            for name, value in values}


def _node_dict(node: Node) -> YamlDict:
    name = node_type(node).name.lower()
    if isinstance(node, ActionNode):
        return {'node': name, 'behaviour': module_spec(node.behaviour).name,
                'parameters': _parameters_dict(node.behaviour, node.parameters),
                'success_probability': node.success_probability}
    if isinstance(node, ConditionNode):
        return {'node': name, 'condition': module_spec(node.condition).name,
                'parameters': _parameters_dict(node.condition, node.parameters)}
    if isinstance(node, Negation):
        return {'node': name, 'child': _node_dict(node.child)}
    return {'node': name, 'children': [_node_dict(child) for child in node.children]}


def _state_dict(state: State) -> YamlDict:
    return {'behaviour': module_spec(state.behaviour).name,
            'parameters': _parameters_dict(state.behaviour, state.parameters),
            'transitions': [{'condition': module_spec(edge.condition).name,
                             'parameters': _parameters_dict(edge.condition, edge.parameters),
                             'target': edge.target} for edge in state.transitions]}


# Reading ------------------------------------------------------------------------------------

def from_yaml_dict(data: object) -> ControlSoftware:
    """Read control software from its plain dict.

    Args:
        data: what `yaml.safe_load` returned.

    Returns:
        The tree (well-formed; check its architecture with `behaviour_tree.validate`), state
        machine or network.

    Raises:
        YamlFormatError: naming the field at fault: unknown or missing key, wrong type,
            unknown module, out-of-domain parameter, bad structure.
    """
    if not isinstance(data, Mapping) or 'type' not in data:
        raise YamlFormatError('type', f'expected a mapping with a type, one of '
                              f'{", ".join(SOFTWARE_TYPES)}')
    kind = data['type']
    if kind == 'behaviour_tree':
        fields = _fields(data, '', ('type', 'root'))
        return _structure(lambda: BehaviourTree(_read_node(fields['root'], 'root')))
    if kind == 'state_machine':
        fields = _fields(data, '', ('type', 'states'))
        states = _list(fields['states'], 'states')
        return _structure(lambda: StateMachine(
            tuple(_read_state(state, f'states[{i}]') for i, state in enumerate(states))))
    if kind == 'neural_network':
        fields = _fields(data, '', ('type', 'weights'))
        return NeuralNetwork(_read_weights(fields['weights']))
    raise YamlFormatError('type', f'expected one of {", ".join(SOFTWARE_TYPES)}, '
                                  f'got {excerpt(kind)}')


def _structure(build: Callable[[], ControlSoftware]) -> ControlSoftware:
    try:
        return build()
    except YamlFormatError:
        raise
    except LocatedError as error:  # the value's own check names the path, as a field path
        raise YamlFormatError(error.path, error.problem) from None


def _join(path: str, key: str) -> str:
    return f'{path}.{key}' if path else key


def _fields(data: object, path: str, keys: tuple[str, ...]) -> Mapping[str, object]:
    if not isinstance(data, Mapping):
        raise YamlFormatError(path or 'software', f'expected a mapping, got {excerpt(data)}')
    for key in data:
        if key not in keys:
            raise YamlFormatError(_join(path, str(key)),
                                  f'unknown key (allowed: {", ".join(keys) or "none"})')
    for key in keys:
        if key not in data:
            raise YamlFormatError(_join(path, key), 'missing')
    return data


def _list(data: object, path: str) -> list[object]:
    if not isinstance(data, list):
        raise YamlFormatError(path, f'expected a list, got {excerpt(data)}')
    return data


def _module(name: object, path: str, modules: type[Behaviour] | type[Condition]
            ) -> Behaviour | Condition:
    specs = BEHAVIOUR_ENTRIES if modules is Behaviour else CONDITION_ENTRIES
    for spec in specs:
        if spec.name == name:
            return spec.module
    allowed = ', '.join(spec.name for spec in specs)
    raise YamlFormatError(path, f'expected one of {allowed}, got {excerpt(name)}')


def _read_parameters(data: object, path: str, module: Behaviour | Condition) -> ParameterValues:
    spec = module_spec(module)
    names = tuple(parameter.name for parameter in spec.parameters)
    if not isinstance(data, Mapping):
        raise YamlFormatError(path, f'expected a mapping of {spec.name} parameters, '
                                    f'got {excerpt(data)}')
    fields = _fields(data, path, names)
    for parameter in spec.parameters:
        problem = parameter_problem(parameter, fields[parameter.name])
        if parameter.kind is ParameterType.INTEGER and not isinstance(fields[parameter.name],
                                                                      int):
            problem = problem or f'expected an integer, got {excerpt(fields[parameter.name])}'
        if problem:
            raise YamlFormatError(_join(path, parameter.name), problem)
    return tuple((name, float(fields[name])) for name in names)  # type: ignore[arg-type]


def _read_node(data: object, path: str) -> Node:
    if not isinstance(data, Mapping) or 'node' not in data:
        raise YamlFormatError(_join(path, 'node'), 'missing (a mapping with a node type)')
    kind = _NODE_NAMES.get(data['node']) if isinstance(data['node'], str) else None
    if kind is None:
        raise YamlFormatError(_join(path, 'node'),
                              f'expected one of {", ".join(_NODE_NAMES)}, '
                              f'got {excerpt(data["node"])}')
    if kind is NodeType.ACTION:
        return _read_action(data, path)
    if kind is NodeType.CONDITION:
        fields = _fields(data, path, ('node', 'condition', 'parameters'))
        condition = _module(fields['condition'], _join(path, 'condition'), Condition)
        return ConditionNode(condition, _read_parameters(fields['parameters'],
                                                         _join(path, 'parameters'), condition))
    if kind is NodeType.NEGATION:
        child = _fields(data, path, ('node', 'child'))['child']
        return Negation(_read_node(child, _join(path, 'child')))
    children = _list(_fields(data, path, ('node', 'children'))['children'],
                     _join(path, 'children'))
    return COMPOSITES[kind](tuple(_read_node(child, f'{path}.children[{index}]')
                                  for index, child in enumerate(children)))


def _read_action(data: Mapping[str, object], path: str) -> ActionNode:
    fields = _fields(data, path, ('node', 'behaviour', 'parameters', 'success_probability'))
    behaviour = _module(fields['behaviour'], _join(path, 'behaviour'), Behaviour)
    parameters = _read_parameters(fields['parameters'], _join(path, 'parameters'), behaviour)
    rho = fields['success_probability']
    if isinstance(rho, bool) or not isinstance(rho, (int, float)) or not 0.0 <= rho <= 1.0:
        raise YamlFormatError(_join(path, 'success_probability'),
                              f'expected a real in [0, 1], got {excerpt(rho)}')
    return ActionNode(behaviour, parameters, float(rho))


def _read_state(data: object, path: str) -> State:
    fields = _fields(data, path, ('behaviour', 'parameters', 'transitions'))
    behaviour = _module(fields['behaviour'], _join(path, 'behaviour'), Behaviour)
    parameters = _read_parameters(fields['parameters'], _join(path, 'parameters'), behaviour)
    edges = _list(fields['transitions'], _join(path, 'transitions'))
    return State(behaviour, parameters, tuple(
        _read_transition(edge, f'{path}.transitions[{index}]')
        for index, edge in enumerate(edges)))


def _read_transition(data: object, path: str) -> Transition:
    fields = _fields(data, path, ('condition', 'parameters', 'target'))
    condition = _module(fields['condition'], _join(path, 'condition'), Condition)
    parameters = _read_parameters(fields['parameters'], _join(path, 'parameters'), condition)
    target = fields['target']
    if isinstance(target, bool) or not isinstance(target, int):
        raise YamlFormatError(_join(path, 'target'),
                              f'expected a state index, got {excerpt(target)}')
    return Transition(condition, parameters, target)


def _read_weights(data: object) -> tuple[float, ...]:
    weights = _list(data, 'weights')
    if len(weights) != NUM_WEIGHTS:
        raise YamlFormatError('weights', f'expected {NUM_WEIGHTS} weights, got {len(weights)}')
    for index, weight in enumerate(weights):
        problem = weight_problem(weight)
        if problem:
            raise YamlFormatError(f'weights[{index}]', problem)
    return tuple(float(weight) for weight in weights)  # type: ignore[arg-type]
