"""Behaviour trees as values: general nodes, Maple's restricted structure and its variants.

Node semantics follow the reference (docs/reference-model.md, "Architectures") and the
paper's definitions:

- `Selector` (?) has no memory: it ticks its children from the left and returns the first
  SUCCESS or RUNNING; if every child fails it fails.
- `SelectorStar` (?*) resumes from the child that last returned RUNNING; it forgets that
  child (back to 0) when it returns SUCCESS or FAILURE.
- `Sequence` (->) has no memory: it returns the first FAILURE or RUNNING; if every child
  succeeds it succeeds.
- `SequenceStar` (->*) resumes from the child that last returned RUNNING; on a failing child it
  returns FAILURE and restarts at 0; when all children succeed it returns SUCCESS and restarts.
- `Negation` swaps SUCCESS and FAILURE and passes RUNNING through.
- `ActionNode` runs its behaviour and returns RUNNING; only with a success probability rho > 0
  (variant SP) does it return SUCCESS, with probability rho. It never fails.
- `ConditionNode` returns SUCCESS when its condition fires, otherwise FAILURE.

When the root returns SUCCESS or FAILURE no action ran to its end and the robot stops for that
step. Behaviours are never reset when the tree switches between actions. `tree_tick.tick` is
the reference interpreter of these rules.
"""

from __future__ import annotations

from dataclasses import dataclass
import enum
from types import MappingProxyType

from maple_controller.modules.catalogue import Behaviour, Condition, module_spec
from maple_controller.software.parameters import (
    LocatedError,
    parameter_values,
    ParameterValues,
    SoftwareError,
)

MAX_BRANCHES = 4
"""Maple and its variants have 1-4 subtrees under the root (paper, Maple's structure)."""

MAX_TREE_DEPTH = 32
"""Deepest tree the formats read (Maple's trees are 3 levels deep, general ones a few more)."""


class TreeError(LocatedError):
    """A tree that is malformed or breaks an architecture's structure. Names the node's path."""


@enum.unique
class NodeStatus(enum.IntEnum):
    """What a node returns when ticked, valued as the tick's status arrays hold it."""

    SUCCESS = 0
    FAILURE = 1
    RUNNING = 2


@enum.unique
class NodeType(enum.IntEnum):
    """Node kinds, valued by their code in the `--bt-config` string."""

    SELECTOR = 0
    SELECTOR_STAR = 1
    SEQUENCE = 2
    SEQUENCE_STAR = 3
    NEGATION = 4
    ACTION = 5
    CONDITION = 6


@dataclass(frozen=True)
class ActionNode:
    """A leaf running a behaviour.

    Attributes:
        behaviour: the low-level behaviour.
        parameters: its parameter values; a mapping is accepted and stored as
            `ParameterValues` in catalogue order.
        success_probability: rho, the probability of returning SUCCESS at a tick (variant SP);
            0 in Maple, where actions only return RUNNING.

    Raises:
        SoftwareError: naming the behaviour and the parameter at fault.
    """

    behaviour: Behaviour
    parameters: ParameterValues = ()
    success_probability: float = 0.0

    def __post_init__(self) -> None:
        """Check the behaviour, its parameters and rho against the catalogue."""
        if not isinstance(self.behaviour, Behaviour):
            raise SoftwareError(f'expected a Behaviour, got {self.behaviour!r}')
        object.__setattr__(self, 'parameters', parameter_values(self.behaviour, self.parameters))
        rho = self.success_probability
        if isinstance(rho, bool) or not isinstance(rho, (int, float)) or not 0.0 <= rho <= 1.0:
            raise SoftwareError(
                f'{module_spec(self.behaviour).name}: success probability: expected a real in '
                f'[0, 1], got {rho!r}')
        object.__setattr__(self, 'success_probability', float(rho))


@dataclass(frozen=True)
class ConditionNode:
    """A leaf testing a condition.

    Attributes:
        condition: the condition.
        parameters: its parameter values (a mapping is accepted, as for `ActionNode`).

    Raises:
        SoftwareError: naming the condition and the parameter at fault.
    """

    condition: Condition
    parameters: ParameterValues = ()

    def __post_init__(self) -> None:
        """Check the condition and its parameters against the catalogue."""
        if not isinstance(self.condition, Condition):
            raise SoftwareError(f'expected a Condition, got {self.condition!r}')
        object.__setattr__(self, 'parameters', parameter_values(self.condition, self.parameters))


@dataclass(frozen=True)
class Negation:
    """Decorator inverting its child's SUCCESS and FAILURE (variant ND)."""

    child: Node


@dataclass(frozen=True)
class Selector:
    """Memory-less selector (?)."""

    children: tuple[Node, ...]


@dataclass(frozen=True)
class SelectorStar:
    """Selector with memory (?*)."""

    children: tuple[Node, ...]


@dataclass(frozen=True)
class Sequence:
    """Memory-less sequence (->)."""

    children: tuple[Node, ...]


@dataclass(frozen=True)
class SequenceStar:
    """Sequence with memory (->*), Maple's root."""

    children: tuple[Node, ...]


Composite = Selector | SelectorStar | Sequence | SequenceStar
Leaf = ActionNode | ConditionNode
Node = Composite | Negation | Leaf

NODE_TYPES: MappingProxyType[type, NodeType] = MappingProxyType({
    Selector: NodeType.SELECTOR, SelectorStar: NodeType.SELECTOR_STAR,
    Sequence: NodeType.SEQUENCE, SequenceStar: NodeType.SEQUENCE_STAR,
    Negation: NodeType.NEGATION, ActionNode: NodeType.ACTION, ConditionNode: NodeType.CONDITION,
})
"""The node type of each node class."""

COMPOSITES: MappingProxyType[NodeType, type] = MappingProxyType({
    NodeType.SELECTOR: Selector, NodeType.SELECTOR_STAR: SelectorStar,
    NodeType.SEQUENCE: Sequence, NodeType.SEQUENCE_STAR: SequenceStar,
})
"""The class of each control-flow node type with children."""


def node_type(node: Node) -> NodeType:
    """Return the type of a node.

    Raises:
        TreeError: if `node` is not a tree node.
    """
    try:
        return NODE_TYPES[type(node)]
    except KeyError:
        raise TreeError('node', f'expected a tree node, got {node!r}') from None


def describe(node: Node) -> str:
    """Return a node in words for messages, e.g. 'condition black_floor' or 'sequence*'."""
    if isinstance(node, ActionNode):
        return f'action {module_spec(node.behaviour).name}'
    if isinstance(node, ConditionNode):
        return f'condition {module_spec(node.condition).name}'
    if not isinstance(node, tuple(NODE_TYPES)):
        return repr(node)
    return node_type(node).name.lower().replace('_star', '*')


def child_paths(node: Node, path: str) -> tuple[tuple[str, Node], ...]:
    """Return (path, child) for each child of `node`, with paths as `validate` names them."""
    if isinstance(node, Negation):
        return ((f'{path}.child', node.child),)
    if isinstance(node, (ActionNode, ConditionNode)):
        return ()
    return tuple((f'{path}.children[{index}]', child) for index, child in enumerate(node.children))


@dataclass(frozen=True)
class BehaviourTree:
    """A well-formed behaviour tree: control-flow nodes have children, leaves are modules.

    Attributes:
        root: the top-level node.

    Raises:
        TreeError: naming the path of the malformed node (`root.children[2].child`).
    """

    root: Node

    def __post_init__(self) -> None:
        """Check that every node is well-formed (not the architecture: see `validate`)."""
        pending = [('root', self.root)]
        while pending:
            path, node = pending.pop()
            _check_node(node, path)
            pending.extend(child_paths(node, path))


def _check_node(node: object, path: str) -> None:
    if isinstance(node, (ActionNode, ConditionNode, Negation)):
        return
    if not isinstance(node, tuple(COMPOSITES.values())):
        raise TreeError(path, f'expected a tree node, got {node!r}')
    if not isinstance(node.children, tuple) or not node.children:
        raise TreeError(path, f'{describe(node)} needs a non-empty tuple of children')


@enum.unique
class TreeArchitecture(enum.Enum):
    """Maple's restricted structure and its Study-3 variants (paper, Study 3).

    All have a root with 1-4 branches of exactly two leaves.
    """

    MAPLE = 'maple'
    """Root ->*, branches ? of (condition, action)."""
    ICFN = 'icfn'
    """Inverted control-flow nodes: root ?*, branches -> of (condition, action)."""
    ND = 'nd'
    """As Maple, with an optional negation decorator above the condition."""
    FL = 'fl'
    """As Maple, with each leaf free: condition or action."""
    CA_CC = 'ca|cc'
    """As Maple, with the right leaf a condition or an action."""
    SP = 'sp'
    """As Maple, with actions succeeding with a tuned probability rho."""


@enum.unique
class _LeafKind(enum.Enum):
    CONDITION = 'a condition'
    NEGATED_CONDITION = 'a negated condition'
    ACTION = 'an action'


@dataclass(frozen=True)
class _Shape:
    root: type
    branch: type
    left: tuple[_LeafKind, ...]
    right: tuple[_LeafKind, ...]
    success_probability: bool = False


_C, _N, _A = _LeafKind.CONDITION, _LeafKind.NEGATED_CONDITION, _LeafKind.ACTION
_SHAPES: MappingProxyType[TreeArchitecture, _Shape] = MappingProxyType({
    TreeArchitecture.MAPLE: _Shape(SequenceStar, Selector, (_C,), (_A,)),
    TreeArchitecture.ICFN: _Shape(SelectorStar, Sequence, (_C,), (_A,)),
    TreeArchitecture.ND: _Shape(SequenceStar, Selector, (_C, _N), (_A,)),
    TreeArchitecture.FL: _Shape(SequenceStar, Selector, (_C, _A), (_C, _A)),
    TreeArchitecture.CA_CC: _Shape(SequenceStar, Selector, (_C,), (_C, _A)),
    TreeArchitecture.SP: _Shape(SequenceStar, Selector, (_C,), (_A,), success_probability=True),
})


def validate(tree: BehaviourTree, architecture: TreeArchitecture) -> None:
    """Check that `tree` has the structure of `architecture`.

    Args:
        tree: a well-formed tree.
        architecture: Maple or one of its variants.

    Raises:
        TreeError: naming the node at fault and what was expected, e.g.
            'root.children[2].children[1]: expected an action, got condition black_floor'.
    """
    shape = _SHAPES[architecture]
    _expect_class(tree.root, shape.root, 'root')
    if not 1 <= len(tree.root.children) <= MAX_BRANCHES:
        raise TreeError('root', f'expected 1-{MAX_BRANCHES} children, '
                        f'got {len(tree.root.children)}')
    for index, branch in enumerate(tree.root.children):
        path = f'root.children[{index}]'
        _expect_class(branch, shape.branch, path)
        if len(branch.children) != 2:
            raise TreeError(path, f'expected 2 children, got {len(branch.children)}')
        sides = zip(branch.children, (shape.left, shape.right), strict=True)
        for side, (leaf, kinds) in enumerate(sides):
            _check_leaf(leaf, kinds, f'{path}.children[{side}]', shape.success_probability)


def _expect_class(node: Node, expected: type, path: str) -> None:
    if not isinstance(node, expected):
        name = NODE_TYPES[expected].name.lower().replace('_star', '*')
        raise TreeError(path, f'expected {name}, got {describe(node)}')


def _leaf_kind(node: Node) -> _LeafKind | None:
    if isinstance(node, ConditionNode):
        return _LeafKind.CONDITION
    if isinstance(node, ActionNode):
        return _LeafKind.ACTION
    if isinstance(node, Negation) and isinstance(node.child, ConditionNode):
        return _LeafKind.NEGATED_CONDITION
    return None


def _check_leaf(node: Node, kinds: tuple[_LeafKind, ...], path: str,
                success_probability: bool) -> None:
    kind = _leaf_kind(node)
    if kind not in kinds:
        if isinstance(node, Negation) and _N in kinds:
            raise TreeError(f'{path}.child', f'expected a condition, got {describe(node.child)}')
        expected = ' or '.join(k.value for k in kinds)
        raise TreeError(path, f'expected {expected}, got {describe(node)}')
    if isinstance(node, ActionNode) and node.success_probability and not success_probability:
        raise TreeError(path, f'expected success probability 0 (only variant SP tunes it), '
                        f'got {node.success_probability!r}')

