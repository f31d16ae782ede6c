"""Compile behaviour trees, one per episode, into node tables, or Maple's into branch tables.

Any well-formed tree (Maple, its five variants, general trees with memory nodes and
negations) compiles to `CompiledTrees`, numbered in preorder, the order a tick visits the
nodes. Trees of Maple's own structure also compile to the smaller `CompiledMapleTrees`,
which `maple_tick` runs (the same commands, fewer passes).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from maple_controller.execution.tables import (
    behaviour_parameter,
    CompileError,
    frozen_table,
    IntArray,
    module_parameter,
    NO_MODULE,
)
from maple_controller.modules.catalogue import Behaviour
from maple_controller.software.behaviour_tree import (
    ActionNode,
    BehaviourTree,
    child_paths,
    ConditionNode,
    Negation,
    Node,
    node_type,
    NodeType,
    TreeArchitecture,
    TreeError,
    validate,
)
from maple_controller.validation import BoolArray, FloatArray

MEMORY_NODE_TYPES = (NodeType.SELECTOR_STAR, NodeType.SEQUENCE_STAR)
SEQUENCE_NODE_TYPES = (NodeType.SEQUENCE, NodeType.SEQUENCE_STAR)
CONTROL_NODE_TYPES = (NodeType.SELECTOR, NodeType.SELECTOR_STAR, NodeType.SEQUENCE,
                      NodeType.SEQUENCE_STAR, NodeType.NEGATION)


@dataclass(frozen=True, eq=False)
class TreeLevel:
    """The control-flow nodes (composites and negations) at one depth of every tree.

    L is the number of such nodes over the batch, K the batch's largest child count.

    Attributes:
        episode: (L,) int64, the episode each node belongs to.
        node: (L,) int64, its node index (preorder) in that episode's tree.
        children: (L, K) int64 child node indices; absent children point at the sink column.
        num_children: (L,) int64.
        remembers: (L,) bool, a memory node (selector* or sequence*).
        carries_on_success: (L,) bool, a sequence (moves on when a child succeeds); a
            selector moves on when a child fails.
        negation: (L,) bool, a negation decorator (one child).
        has_memory: some node of the level remembers.
        has_negation: some node of the level is a negation.
    """

    episode: IntArray
    node: IntArray
    children: IntArray
    num_children: IntArray
    remembers: BoolArray
    carries_on_success: BoolArray
    negation: BoolArray
    has_memory: bool
    has_negation: bool


@dataclass(frozen=True, eq=False)
class TreeLeaves:
    """The leaves of one kind (conditions, or actions) over a batch of trees.

    Attributes:
        episode: (L,) int64, the episode each leaf belongs to.
        node: (L,) int64, its node index (preorder) in that episode's tree.
    """

    episode: IntArray
    node: IntArray


@dataclass(frozen=True, eq=False)
class CompiledTrees:
    """A batch of behaviour trees as node tables, nodes numbered in preorder (tick order).

    Every per-node array has M + 1 columns: M is the largest tree's node count and the last
    column is a sink that absent children point at, so scatters need no masks. Node 0 is
    the root.

    Attributes:
        node_type: (B, M + 1) int64 `NodeType` codes; -1 for padding and the sink.
        module: (B, M + 1) int64 behaviour code of actions, condition code of conditions,
            `NO_MODULE` elsewhere.
        parameter: (B, M + 1) float64, the behaviour parameter of actions (rwm, att or rep),
            0 elsewhere.
        p: (B, M + 1) float64, the parameter p of conditions (beta, or xi), 0 elsewhere.
        w: (B, M + 1) float64, the parameter w of conditions (eta), 0 elsewhere.
        success_probability: (B, M + 1) float64, rho of actions, 0 elsewhere.
        levels: the control-flow nodes by depth, root level first.
        paths: per episode, each node's path as `tree_tick` names it ('root.children[0]').
        conditions: every condition leaf of the batch.
        actions: every action leaf of the batch.
        explorations: every action leaf of the batch that runs exploration.
    """

    node_type: IntArray
    module: IntArray
    parameter: FloatArray
    p: FloatArray
    w: FloatArray
    success_probability: FloatArray
    levels: tuple[TreeLevel, ...]
    paths: tuple[tuple[str, ...], ...]
    conditions: TreeLeaves
    actions: TreeLeaves
    explorations: TreeLeaves

    @property
    def num_episodes(self) -> int:
        """B."""
        return int(self.node_type.shape[0])

    @property
    def num_nodes(self) -> int:
        """M + 1, the node columns including the sink."""
        return int(self.node_type.shape[1])



@dataclass(frozen=True, eq=False)
class CompiledMapleTrees:
    """A batch of trees of Maple's own structure (`TreeArchitecture.MAPLE`) as branch tables.

    Every tree is a sequence* root over 1-4 selector branches of (condition, action), so
    a branch is a row: K is the batch's largest branch count, and column K is a sink that
    no branch occupies (a robot whose root succeeds drives no branch: it reads the sink).
    Node indices are those of `flatten_tree` (preorder), which key the conditions' draws
    as in `CompiledTrees`.

    Attributes:
        num_branches: (B,) int64, the root's children.
        condition: (B, K) int64 condition code of each branch (`NO_MODULE` for padding).
        condition_node: (B, K) int64 preorder index of each branch's condition leaf.
        p: (B, K) float64, the parameter p of each branch's condition.
        w: (B, K) float64, its parameter w.
        behaviour: (B, K + 1) int64 behaviour code of each branch's action (`NO_MODULE`
            for padding and the sink).
        parameter: (B, K + 1) float64 its behaviour parameter, 0 for padding and the sink.
    """

    num_branches: IntArray
    condition: IntArray
    condition_node: IntArray
    p: FloatArray
    w: FloatArray
    behaviour: IntArray
    parameter: FloatArray

    @property
    def num_episodes(self) -> int:
        """B."""
        return int(self.num_branches.shape[0])

    @property
    def sink(self) -> int:
        """K, the column of the branch tables no branch occupies."""
        return int(self.condition.shape[1])


@dataclass(frozen=True)
class _FlatNode:
    node: Node
    path: str
    depth: int
    children: tuple[int, ...]


def flatten_tree(tree: BehaviourTree) -> tuple[_FlatNode, ...]:
    """Return the nodes of `tree` in preorder, the order a tick visits them.

    Args:
        tree: the tree.

    Returns:
        One entry per node (root first) with its path, depth and children's indices.
    """
    flat: list[_FlatNode] = []

    def visit(node: Node, path: str, depth: int) -> int:
        index = len(flat)
        flat.append(_FlatNode(node, path, depth, ()))
        children = tuple(visit(child, child_path, depth + 1)
                         for child_path, child in child_paths(node, path))
        flat[index] = _FlatNode(node, path, depth, children)
        return index

    visit(tree.root, 'root', 0)
    return tuple(flat)


def _leaf_row(node: Node) -> tuple[int, float, float, float, float]:
    """Return (module, parameter, p, w, rho) of a node."""
    if isinstance(node, ActionNode):
        parameter = behaviour_parameter(node.behaviour, node.parameters)
        return int(node.behaviour), parameter, 0.0, 0.0, node.success_probability
    if isinstance(node, ConditionNode):
        values = node.parameters
        p, w = module_parameter(values, 'p'), module_parameter(values, 'w')
        return int(node.condition), 0.0, p, w, 0.0
    return NO_MODULE, 0.0, 0.0, 0.0, 0.0


def _level(rows: list[tuple[int, int, _FlatNode]], width: int, sink: int) -> TreeLevel:
    children = np.full((len(rows), width), sink, dtype=np.int64)
    for row, (_, _, flat) in enumerate(rows):
        children[row, :len(flat.children)] = flat.children
    kinds = [node_type(flat.node) for _, _, flat in rows]
    negations = [isinstance(f.node, Negation) for _, _, f in rows]
    return TreeLevel(
        episode=frozen_table(np.array([e for e, _, _ in rows], dtype=np.int64)),
        node=frozen_table(np.array([j for _, j, _ in rows], dtype=np.int64)),
        children=frozen_table(children),
        num_children=frozen_table(np.array([len(f.children) for _, _, f in rows], dtype=np.int64)),
        remembers=frozen_table(np.array([k in MEMORY_NODE_TYPES for k in kinds], dtype=np.bool_)),
        carries_on_success=frozen_table(np.array([k in SEQUENCE_NODE_TYPES for k in kinds],
                                            dtype=np.bool_)),
        negation=frozen_table(np.array(negations, dtype=np.bool_)),
        has_memory=any(k in MEMORY_NODE_TYPES for k in kinds), has_negation=any(negations))


def _tree_levels(flats: list[tuple[_FlatNode, ...]], sink: int) -> tuple[TreeLevel, ...]:
    width = max((len(f.children) for flat in flats for f in flat), default=1) or 1
    max_depth = max(f.depth for flat in flats for f in flat)
    rows: list[list[tuple[int, int, _FlatNode]]] = [[] for _ in range(max_depth + 1)]
    for episode, flat in enumerate(flats):
        for index, entry in enumerate(flat):
            if node_type(entry.node) in CONTROL_NODE_TYPES:
                rows[entry.depth].append((episode, index, entry))
    return tuple(_level(level_rows, width, sink) for level_rows in rows if level_rows)


def _leaves(selected: BoolArray) -> TreeLeaves:
    episode, node = np.nonzero(selected)
    return TreeLeaves(frozen_table(episode.astype(np.int64)), frozen_table(node.astype(np.int64)))


def compile_trees(trees: Sequence[BehaviourTree]) -> CompiledTrees:
    """Compile behaviour trees, one per episode, into node tables.

    Args:
        trees: B well-formed trees (any architecture).

    Returns:
        The batch's `CompiledTrees`.
    """
    flats = [flatten_tree(tree) for tree in trees]
    sink = max(len(flat) for flat in flats)
    shape = (len(flats), sink + 1)
    node_types = np.full(shape, -1, dtype=np.int64)
    modules = np.full(shape, NO_MODULE, dtype=np.int64)
    reals = np.zeros((4, *shape))
    for episode, flat in enumerate(flats):
        for index, entry in enumerate(flat):
            node_types[episode, index] = int(node_type(entry.node))
            module, *values = _leaf_row(entry.node)
            modules[episode, index] = module
            reals[:, episode, index] = values
    parameter, p, w, rho = (frozen_table(np.array(row)) for row in reals)
    return CompiledTrees(
        node_type=frozen_table(node_types), module=frozen_table(modules), parameter=parameter,
        p=p, w=w,
        success_probability=rho, levels=_tree_levels(flats, sink),
        paths=tuple(tuple(entry.path for entry in flat) for flat in flats),
        conditions=_leaves(node_types == NodeType.CONDITION),
        actions=_leaves(node_types == NodeType.ACTION),
        explorations=_leaves((node_types == NodeType.ACTION)
                             & (modules == Behaviour.EXPLORATION)))


def has_maple_structure(tree: BehaviourTree) -> bool:
    """Return True when `tree` has Maple's own structure (`TreeArchitecture.MAPLE`)."""
    try:
        validate(tree, TreeArchitecture.MAPLE)
    except TreeError:
        return False
    return True


def compile_maple_trees(trees: Sequence[BehaviourTree]) -> CompiledMapleTrees:
    """Compile trees of Maple's own structure, one per episode, into branch tables.

    Args:
        trees: B trees for which `has_maple_structure` holds.

    Returns:
        The batch's `CompiledMapleTrees`.

    Raises:
        CompileError: naming the first tree that does not have Maple's structure.
    """
    for episode, tree in enumerate(trees):
        if not has_maple_structure(tree):
            raise CompileError(f"software[{episode}]: expected a tree of Maple's structure")
    flats = [flatten_tree(tree) for tree in trees]
    width = max(len(flat[0].children) for flat in flats)
    shape = (len(flats), width)
    tables: dict[str, NDArray] = {
        'num_branches': np.array([len(flat[0].children) for flat in flats], dtype=np.int64),
        'condition': np.full(shape, NO_MODULE, dtype=np.int64),
        'condition_node': np.zeros(shape, dtype=np.int64),
        'p': np.zeros(shape), 'w': np.zeros(shape),
        'behaviour': np.full((len(flats), width + 1), NO_MODULE, dtype=np.int64),
        'parameter': np.zeros((len(flats), width + 1)),
    }
    for episode, flat in enumerate(flats):
        for branch, selector in enumerate(flat[0].children):
            condition, action = flat[selector].children
            slot = (episode, branch)
            tables['condition'][slot], _, tables['p'][slot], tables['w'][slot], _ = (
                _leaf_row(flat[condition].node))
            tables['condition_node'][slot] = condition
            tables['behaviour'][slot], tables['parameter'][slot], *_ = (
                _leaf_row(flat[action].node))
    return CompiledMapleTrees(**{name: frozen_table(table) for name, table in tables.items()})
