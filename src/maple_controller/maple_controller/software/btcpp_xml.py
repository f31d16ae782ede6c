"""Behaviour trees to and from BehaviorTree.CPP v4 XML, with a Groot2 `TreeNodesModel`.

Control-flow nodes map to the BT.CPP v4 nodes with the same memory semantics:

| here | BT.CPP v4 | why |
|---|---|---|
| Selector (?) | `ReactiveFallback` | restarts from the first child at every tick |
| Selector* (?*) | `Fallback` | ticks the RUNNING child again; restarts after SUCCESS/FAILURE |
| Sequence (->) | `ReactiveSequence` | restarts from the first child at every tick |
| Sequence* (->*) | `Sequence` | ticks the RUNNING child again; restarts after FAILURE/SUCCESS |
| Negation | `Inverter` | swaps SUCCESS and FAILURE |

(`SequenceWithMemory` would not restart after a failure, so it is not Sequence*.) Modules are
custom `Action` / `Condition` nodes named in CapWords (`AntiPhototaxis`, `BlackFloor`) with
their AutoMoDe parameters as input ports (`rwm`, `att`, `rep`, `p`, `w`); every action also
has the port `success_probability` (rho, 0 in Maple). The `TreeNodesModel` declares all
twelve modules so that Groot2 can open and edit the tree.
"""

from __future__ import annotations

from types import MappingProxyType
import xml.etree.ElementTree as ElementTree

from maple_controller.modules.catalogue import (
    Behaviour,
    BEHAVIOUR_ENTRIES,
    Condition,
    CONDITION_ENTRIES,
    module_spec,
    ModuleSpec,
    ParameterType,
)
from maple_controller.software.behaviour_tree import (
    ActionNode,
    BehaviourTree,
    child_paths,
    COMPOSITES,
    ConditionNode,
    MAX_TREE_DEPTH,
    Negation,
    Node,
    node_type,
    NodeType,
)
from maple_controller.software.parameters import (
    canonical_number,
    describe_domain,
    LocatedError,
    parse_number,
)
from maple_controller.user_input import excerpt

DEFAULT_TREE_ID = 'MapleTree'
SUCCESS_PROBABILITY_PORT = 'success_probability'
CONTROL_TAGS: MappingProxyType[NodeType, str] = MappingProxyType({
    NodeType.SELECTOR: 'ReactiveFallback', NodeType.SELECTOR_STAR: 'Fallback',
    NodeType.SEQUENCE: 'ReactiveSequence', NodeType.SEQUENCE_STAR: 'Sequence',
    NodeType.NEGATION: 'Inverter',
})
"""The BT.CPP v4 node of each control-flow node type (see the module docstring)."""
_TAG_TYPES = MappingProxyType({tag: kind for kind, tag in CONTROL_TAGS.items()})
_IGNORED_ATTRIBUTES = ('name',)


class XmlFormatError(LocatedError):
    """Invalid tree XML; `path` is the node (`root.children[1]`) or `xml` for the document."""


def module_id(module: Behaviour | Condition) -> str:
    """Return a module's BT.CPP node ID, e.g. `AntiPhototaxis` or `BlackFloor`."""
    return ''.join(word.capitalize() for word in module_spec(module).name.split('_'))


_MODULES = MappingProxyType({module_id(spec.module): spec
                             for spec in (*BEHAVIOUR_ENTRIES, *CONDITION_ENTRIES)})


# Writing ------------------------------------------------------------------------------------

def to_btcpp_xml(tree: BehaviourTree, tree_id: str = DEFAULT_TREE_ID) -> str:
    """Return the BT.CPP v4 XML document of a tree, with the `TreeNodesModel` for Groot2.

    Args:
        tree: any well-formed tree.
        tree_id: the `BehaviorTree` ID, also `main_tree_to_execute`.

    Returns:
        The document text; `from_btcpp_xml` gives `tree` back.
    """
    document = ElementTree.Element('root', {'BTCPP_format': '4', 'main_tree_to_execute': tree_id})
    main = ElementTree.SubElement(document, 'BehaviorTree', {'ID': tree_id})
    main.append(_element(tree.root, 'root'))
    document.append(tree_nodes_model())
    ElementTree.indent(document, space='  ')
    text = ElementTree.tostring(document, encoding='unicode')
    return f'<?xml version="1.0" encoding="UTF-8"?>\n{text}\n'


def _element(node: Node, path: str) -> ElementTree.Element:
    if isinstance(node, ActionNode):
        attributes = _ports(node.parameters)
        attributes[SUCCESS_PROBABILITY_PORT] = canonical_number(node.success_probability)
        return ElementTree.Element(module_id(node.behaviour), attributes)
    if isinstance(node, ConditionNode):
        return ElementTree.Element(module_id(node.condition), _ports(node.parameters))
    element = ElementTree.Element(CONTROL_TAGS[node_type(node)])
    element.extend(_element(child, child_path) for child_path, child in child_paths(node, path))
    return element


def _ports(values: tuple[tuple[str, float], ...]) -> dict[str, str]:
    return {name: canonical_number(value) for name, value in values}


def tree_nodes_model() -> ElementTree.Element:
    """Return the `TreeNodesModel` declaring the twelve modules and their ports for Groot2."""
    model = ElementTree.Element('TreeNodesModel')
    for spec in BEHAVIOUR_ENTRIES:
        action = ElementTree.SubElement(model, 'Action', {'ID': module_id(spec.module)})
        _declare_ports(action, spec)
        port = ElementTree.SubElement(action, 'input_port', {
            'name': SUCCESS_PROBABILITY_PORT, 'type': 'double', 'default': '0'})
        port.text = 'rho, probability of returning SUCCESS at a tick, a real in [0, 1]'
    for spec in CONDITION_ENTRIES:
        _declare_ports(ElementTree.SubElement(model, 'Condition', {'ID': module_id(spec.module)}),
                       spec)
    return model


def _declare_ports(element: ElementTree.Element, spec: ModuleSpec) -> None:
    for parameter in spec.parameters:
        kind = 'int' if parameter.kind is ParameterType.INTEGER else 'double'
        port = ElementTree.SubElement(element, 'input_port', {'name': parameter.name,
                                                              'type': kind})
        port.text = f'{parameter.symbol}, {describe_domain(parameter)}'


# Reading ------------------------------------------------------------------------------------

def from_btcpp_xml(text: str) -> BehaviourTree:
    """Read the main tree of a BT.CPP v4 XML document.

    Args:
        text: a document as `to_btcpp_xml` writes it (a `TreeNodesModel` is allowed and not
            read; a node's `name` attribute is allowed and ignored).

    Returns:
        The well-formed tree; check its architecture with `behaviour_tree.validate`.

    Raises:
        XmlFormatError: naming the node path and element at fault: malformed XML, another
            format version, unknown element or port, a missing or out-of-domain port.
    """
    try:
        document = ElementTree.fromstring(text)
    except ElementTree.ParseError as error:
        raise XmlFormatError('xml', f'not well-formed XML ({error})') from None
    if document.tag != 'root' or document.get('BTCPP_format') != '4':
        raise XmlFormatError('xml', 'expected <root BTCPP_format="4">')
    main = _main_tree(document)
    children = list(main)
    if len(children) != 1:
        raise XmlFormatError('xml', f'<BehaviorTree ID="{main.get("ID")}"> needs exactly one '
                             f'child, got {len(children)}')
    return BehaviourTree(_read_element(children[0], 'root'))


def _main_tree(document: ElementTree.Element) -> ElementTree.Element:
    trees = []
    for element in document:
        if element.tag not in ('BehaviorTree', 'TreeNodesModel'):
            raise XmlFormatError('xml', f'unexpected <{element.tag}> in <root> (expected '
                                 f'<BehaviorTree> or <TreeNodesModel>)')
        if element.tag == 'BehaviorTree':
            trees.append(element)
    wanted = document.get('main_tree_to_execute')
    chosen = [tree for tree in trees if wanted is None or tree.get('ID') == wanted]
    if len(chosen) != 1:
        raise XmlFormatError('xml', f'expected one <BehaviorTree> (main_tree_to_execute '
                             f'{excerpt(wanted)}), found {len(chosen)}')
    return chosen[0]


def _read_element(element: ElementTree.Element, path: str) -> Node:
    if path.count('.') > MAX_TREE_DEPTH:
        raise XmlFormatError(path, f'expected a tree at most {MAX_TREE_DEPTH} levels deep')
    tag = element.tag
    if tag in _MODULES:
        if len(element):
            raise XmlFormatError(path, f'<{tag}> is a leaf and has no children')
        return _read_leaf(element, _MODULES[tag], path)
    if tag not in _TAG_TYPES:
        allowed = ', '.join((*_TAG_TYPES, *_MODULES))
        raise XmlFormatError(path, f'unknown element <{tag}> (expected one of {allowed})')
    _check_attributes(element, (), path)
    kind = _TAG_TYPES[tag]
    children = list(element)
    if kind is NodeType.NEGATION:
        if len(children) != 1:
            raise XmlFormatError(path, f'<{tag}> needs exactly one child, got {len(children)}')
        return Negation(_read_element(children[0], f'{path}.child'))
    if not children:
        raise XmlFormatError(path, f'<{tag}> needs at least one child')
    return COMPOSITES[kind](tuple(_read_element(child, f'{path}.children[{index}]')
                                  for index, child in enumerate(children)))


def _check_attributes(element: ElementTree.Element, ports: tuple[str, ...], path: str) -> None:
    for attribute in element.attrib:
        if attribute not in ports and attribute not in _IGNORED_ATTRIBUTES:
            allowed = ', '.join(ports) or 'none'
            raise XmlFormatError(path, f'<{element.tag}> has no port {excerpt(attribute)} '
                                 f'(ports: {allowed})')
    for port in ports:
        if port not in element.attrib:
            raise XmlFormatError(path, f'<{element.tag}> misses port {excerpt(port)}')


def _read_leaf(element: ElementTree.Element, spec: ModuleSpec, path: str) -> Node:
    names = tuple(parameter.name for parameter in spec.parameters)
    is_action = isinstance(spec.module, Behaviour)
    _check_attributes(element, (*names, SUCCESS_PROBABILITY_PORT) if is_action else names, path)
    values = []
    for parameter in spec.parameters:
        text = element.attrib[parameter.name]
        value = parse_number(text, parameter.kind is ParameterType.INTEGER)
        if value is None or not parameter.contains(value):
            raise XmlFormatError(path, f'<{element.tag}> port {parameter.name}: expected '
                                 f'{describe_domain(parameter)}, got {excerpt(text)}')
        values.append((parameter.name, value))
    if not is_action:
        return ConditionNode(spec.module, tuple(values))  # type: ignore[arg-type]
    text = element.attrib[SUCCESS_PROBABILITY_PORT]
    rho = parse_number(text, integer=False)
    if rho is None or not 0.0 <= rho <= 1.0:
        raise XmlFormatError(path, f'<{element.tag}> port {SUCCESS_PROBABILITY_PORT}: expected '
                             f'a real in [0, 1], got {excerpt(text)}')
    return ActionNode(spec.module, tuple(values), rho)  # type: ignore[arg-type]
