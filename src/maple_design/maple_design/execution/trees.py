"""Behaviour trees ticked robot by robot in compiled loops: Maple's short tick and the general one.

Each kernel runs one control step of a batch of trees (the episodes of one kind in a batch),
input processing and behaviours included, and writes the robots' wheel speeds. Both tick
as `maple_controller.execution.trees` does, bit for bit: a condition's draw is keyed by its
node index (preorder), an action's success draw (variant SP) too, the last action ticked
drives the wheels (none if the root returns SUCCESS or FAILURE), and every action ticked
keeps its behaviour's new state. The general tick walks the tree depth first with an
explicit stack, as the scalar recursive tick of `tests/oracles` does.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from maple_controller.execution.trees.compile import CompiledTrees
from maple_controller.software.behaviour_tree import NodeStatus, NodeType
from maple_design.execution.input_processing import (
    FloatArray,
    input_scratch,
    InputHistories,
    ReadingArrays,
    robot_inputs,
)
from maple_design.execution.jit import compiled, inlined, step_key, uniform_from_step_key
from maple_design.execution.modules import fires, ProfileValues, run_behaviour

IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

_SUCCESS, _FAILURE, _RUNNING = (int(status) for status in NodeStatus)
_NOT_YET = -1  # no child has returned to the node on top of the stack
(_SELECTOR, _SELECTOR_STAR, _SEQUENCE, _SEQUENCE_STAR, _NEGATION, _ACTION,
 _CONDITION) = (int(kind) for kind in NodeType)


class MapleTreeTables(NamedTuple):
    """The tables of `CompiledMapleTrees` that Maple's short tick reads, K episodes.

    Attributes:
        num_branches: (K,) the root's branches.
        condition: (K, W) each branch's condition code.
        condition_node: (K, W) that condition's node index (its draw).
        p: (K, W) the condition's parameter p.
        w: (K, W) the condition's parameter w.
        behaviour: (K, W + 1) each branch's behaviour code (the sink's last).
        parameter: (K, W + 1) that behaviour's parameter.
    """

    num_branches: IntArray
    condition: IntArray
    condition_node: IntArray
    p: FloatArray
    w: FloatArray
    behaviour: IntArray
    parameter: FloatArray


class TreeTables(NamedTuple):
    """The tables of `CompiledTrees` that the general tick reads, K episodes of M + 1 nodes.

    Attributes:
        node_type: (K, M + 1) each node's `NodeType` code.
        module: (K, M + 1) a leaf's module code (`NO_MODULE` elsewhere).
        parameter: (K, M + 1) an action's behaviour parameter.
        p: (K, M + 1) a condition's parameter p.
        w: (K, M + 1) a condition's parameter w.
        success_probability: (K, M + 1) an action's success probability (variant SP).
        children: (K, M + 1, C) each node's children (`child_tables`).
        num_children: (K, M + 1) their count (`child_tables`).
    """

    node_type: IntArray
    module: IntArray
    parameter: FloatArray
    p: FloatArray
    w: FloatArray
    success_probability: FloatArray
    children: IntArray
    num_children: IntArray


class TreeState(NamedTuple):
    """What a tree tick keeps between steps, per robot, updated in place.

    Attributes:
        memory: the child a memory node resumes from: (K, N) for Maple's root, (K, M + 1, N)
            per node for the general tick.
        turn_steps_left: each action's exploration turn steps left: (K, W + 1, N) per
            branch for Maple's tick, (K, M + 1, N) per node for the general one.
        turn_left: as `turn_steps_left`, bool, each action's turn direction.
    """

    memory: IntArray
    turn_steps_left: IntArray
    turn_left: BoolArray


def child_tables(trees: CompiledTrees) -> tuple[IntArray, IntArray]:
    """Return each node's children and their count, from the levels of `CompiledTrees`.

    Returns:
        (children, num_children): (B, M + 1, K) int64 child node indices (the sink where
        absent) and (B, M + 1) int64 (0 for leaves, padding and the sink).
    """
    width = max((level.children.shape[1] for level in trees.levels), default=1)
    shape = (trees.num_episodes, trees.num_nodes)
    children = np.full((*shape, width), trees.num_nodes - 1, dtype=np.int64)
    num_children = np.zeros(shape, dtype=np.int64)
    for level in trees.levels:
        children[level.episode, level.node, :level.children.shape[1]] = level.children
        num_children[level.episode, level.node] = level.num_children
    return children, num_children


@inlined
def _maple_robot(k: int, i: int, tables: MapleTreeTables, state: TreeState, inputs: FloatArray,
                 profile: ProfileValues, condition_key: np.uint64, turn_key: np.uint64
                 ) -> tuple[float, float]:
    """Tick robot i of episode k's Maple tree; return its wheels (`_maple_tick`)."""
    num_branches, condition, condition_node = (tables.num_branches, tables.condition,
                                               tables.condition_node)
    p, w, behaviour, parameter = tables.p, tables.w, tables.behaviour, tables.parameter
    memory, turn_steps_left, turn_left = state.memory, state.turn_steps_left, state.turn_left
    driver = condition.shape[1]  # the sink: the root succeeds
    for branch in range(memory[k, i], num_branches[k]):
        if not fires(condition[k, branch], inputs, p[k, branch], w[k, branch], profile,
                     condition_key, condition_node[k, branch]):
            driver = branch
            break
    left, right, steps_left, new_turn_left = run_behaviour(
        behaviour[k, driver], inputs, parameter[k, driver], turn_steps_left[k, driver, i],
        turn_left[k, driver, i], turn_key, profile)
    turn_steps_left[k, driver, i], turn_left[k, driver, i] = steps_left, new_turn_left
    memory[k, i] = 0 if driver == condition.shape[1] else driver
    return left, right


@compiled
def step_maple_trees(readings: ReadingArrays, robot_ids: IntArray, episodes: IntArray,
                     histories: InputHistories, units: FloatArray,
                     profile: ProfileValues, keys: NDArray[np.uint64], step: np.uint64,
                     tables: MapleTreeTables, state: TreeState, wheels: FloatArray) -> None:
    """Run one step of Maple's short tick for the K episodes of a batch that run Maple trees.

    Args:
        readings: this step's readings of the whole batch (`reading_arrays`).
        robot_ids: (B, N) int64 robot ids.
        episodes: (K,) int64, the batch's episodes these trees run, in table order.
        histories: the batch's input buffers (`initial_histories`), updated in place.
        units: (8, 2) `label_units`.
        profile: the module profile.
        keys: (2, K, N) uint64 `EpisodeKeys` on `MAPLE_TREE_STREAMS`.
        step: the control step.
        tables: the `MapleTreeTables` of these episodes.
        state: their `TreeState` (memory (K, N), the behaviour state (K, W + 1, N)), updated
            in place.
        wheels: (B, N, 2) out, the wheel speeds of these episodes' robots, m/s.
    """
    terms, inputs = input_scratch(readings)
    for k in range(episodes.size):
        b = episodes[k]
        for i in range(robot_ids.shape[1]):
            robot_inputs(readings, robot_ids[b, i], b, i, histories.ground, histories.messages,
                         units, terms, inputs)
            wheels[b, i, 0], wheels[b, i, 1] = _maple_robot(
                k, i, tables, state, inputs, profile, step_key(keys[0, k, i], step),
                step_key(keys[1, k, i], step))


@compiled
def _tick_leaf(k: int, i: int, node: int, tables: TreeTables, state: TreeState,
               inputs: FloatArray, profile: ProfileValues, step_keys: tuple
               ) -> tuple[int, float, float]:
    """Tick a leaf; return its status and, for an action, its behaviour's wheels."""
    node_type, module, parameter = tables.node_type, tables.module, tables.parameter
    p, w, success_probability = tables.p, tables.w, tables.success_probability
    condition_key, success_key, turn_key = step_keys
    if node_type[k, node] == _CONDITION:
        fired = fires(module[k, node], inputs, p[k, node], w[k, node], profile, condition_key,
                      node)
        return (_SUCCESS if fired else _FAILURE), 0.0, 0.0
    turn_steps_left, turn_left = state.turn_steps_left, state.turn_left
    rho = success_probability[k, node]
    succeeded = rho > 0.0 and uniform_from_step_key(success_key, np.uint64(node)) < rho
    left, right, steps_left, new_turn_left = run_behaviour(
        module[k, node], inputs, parameter[k, node], turn_steps_left[k, node, i],
        turn_left[k, node, i], turn_key, profile)
    turn_steps_left[k, node, i], turn_left[k, node, i] = steps_left, new_turn_left
    return (_SUCCESS if succeeded else _RUNNING), left, right


@compiled
def _remembers(kind: int) -> bool:
    """Return whether a node of this `NodeType` code is a memory node (selector*, sequence*)."""
    return kind == _SELECTOR_STAR or kind == _SEQUENCE_STAR


@compiled
def _finish_control(kind: int, returned: int, slot: int, count: int) -> tuple[int, int]:
    """Return a control node's status after a child returned, and its last child ticked.

    `_NOT_YET` as the status: the node ticks its next child, slot + 1.
    """
    if kind == _NEGATION:
        return (returned if returned == _RUNNING else
                (_FAILURE if returned == _SUCCESS else _SUCCESS)), 0
    carry = _SUCCESS if kind == _SEQUENCE or kind == _SEQUENCE_STAR else _FAILURE
    if returned != carry:
        return returned, slot
    if slot + 1 < count:
        return _NOT_YET, slot + 1
    return carry, count - 1


@compiled
def _tick_tree(k: int, i: int, tables: TreeTables, state: TreeState, inputs: FloatArray,
               profile: ProfileValues, step_keys: tuple, stack: IntArray
               ) -> tuple[float, float]:
    """Tick robot i of episode k's tree depth first; return the driver's wheels (0 if none).

    `stack` is (2, M + 1) scratch: the nodes being ticked, root first, and the child slot
    each one is at.
    """
    node_type, children, num_children = tables.node_type, tables.children, tables.num_children
    memory = state.memory
    left, right, top, returned = 0.0, 0.0, 0, _NOT_YET
    stack[0, 0], stack[1, 0] = 0, memory[k, 0, i] if _remembers(node_type[k, 0]) else 0
    while True:
        node, slot = stack[0, top], stack[1, top]
        kind = node_type[k, node]
        if kind == _ACTION or kind == _CONDITION:
            status, leaf_left, leaf_right = _tick_leaf(k, i, node, tables, state, inputs,
                                                       profile, step_keys)
            if kind == _ACTION:
                left, right = leaf_left, leaf_right
        else:
            status, last = _NOT_YET, slot
            if returned != _NOT_YET:
                status, last = _finish_control(kind, returned, slot, num_children[k, node])
            if status == _NOT_YET:
                stack[1, top] = last
                child = children[k, node, last]
                top += 1
                stack[0, top] = child
                stack[1, top] = memory[k, child, i] if _remembers(node_type[k, child]) else 0
                returned = _NOT_YET
                continue
            if _remembers(kind):
                memory[k, node, i] = last if status == _RUNNING else 0
        top -= 1
        if top < 0:
            return (left, right) if status == _RUNNING else (0.0, 0.0)
        returned = status


@compiled
def step_trees(readings: ReadingArrays, robot_ids: IntArray, episodes: IntArray,
               histories: InputHistories, units: FloatArray,
               profile: ProfileValues, keys: NDArray[np.uint64], step: np.uint64,
               tables: TreeTables, state: TreeState, wheels: FloatArray) -> None:
    """Run one step of the general tick for the K episodes of a batch that run these trees.

    Args:
        readings: as `step_maple_trees`.
        robot_ids: as `step_maple_trees`.
        episodes: as `step_maple_trees`.
        histories: as `step_maple_trees`.
        units: as `step_maple_trees`.
        profile: the module profile.
        keys: (3, K, N) uint64 `EpisodeKeys` on `TREE_STREAMS`.
        step: the control step.
        tables: the `TreeTables` of these episodes.
        state: their `TreeState`, each array (K, M + 1, N), updated in place.
        wheels: (B, N, 2) out, the wheel speeds of these episodes' robots, m/s.
    """
    terms, inputs = input_scratch(readings)
    stack = np.empty((2, tables.node_type.shape[1]), dtype=np.int64)
    for k in range(episodes.size):
        b = episodes[k]
        for i in range(robot_ids.shape[1]):
            robot_inputs(readings, robot_ids[b, i], b, i, histories.ground, histories.messages,
                         units, terms, inputs)
            step_keys = (step_key(keys[0, k, i], step), step_key(keys[1, k, i], step),
                         step_key(keys[2, k, i], step))
            wheels[b, i, 0], wheels[b, i, 1] = _tick_tree(k, i, tables, state, inputs, profile,
                                                          step_keys, stack)
