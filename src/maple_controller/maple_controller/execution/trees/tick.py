"""Vectorised tick of compiled behaviour trees over (B, N) robots.

The semantics are in docs/reference-model.md, "Architectures".

One tick is four array passes, for any tree the values allow (Maple, its five variants, and
general trees with memory nodes and negations):

1. `reachable_nodes`: top-down, the nodes this tick can reach given the memory nodes'
   resume indices (a memory node skips the children before the one it remembers).
2. `leaf_success`: every condition leaf of the batch is evaluated for every robot in one
   table-driven pass (each leaf by its own module code), and so is each action's success
   draw (variant SP); only the reachable leaves keep their outcome. Draws are keyed by
   (seed, robot, step, node index), so a leaf that is reachable but not ticked this time
   has the outcome it would have had if ticked.
3. `resolve_tick`: bottom-up statuses, then top-down the nodes actually ticked and the new
   memory, exactly as a scalar recursive tick does (the test oracle).
4. `plan_actions`: the last action ticked drives the wheels, each robot's driver run in one
   table-driven pass over all behaviours (a root that returns SUCCESS or FAILURE stops
   the robot for the step); every ticked action updates its own behaviour state (one
   instance per action node, never reset), which only exploration has: every exploration
   leaf runs for every robot, and a ticked one keeps its new state.

Node-by-robot arrays are shaped (B, M + 1, N): episode, node (preorder, last column the
sink of `CompiledTrees`), robot.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from maple_controller.execution.executor import CompiledExecutor, Executor, keyed, ran, StepPlan
from maple_controller.execution.tables import IntArray
from maple_controller.execution.trees._maple_tick import MapleTreeExecutor
from maple_controller.execution.trees.compile import (
    compile_maple_trees,
    compile_trees,
    CompiledTrees,
    has_maple_structure,
    TreeLevel,
)
from maple_controller.input_processing import ModuleInputs
from maple_controller.modules.behaviours import (
    BehaviourCall,
    BehaviourState,
    explore,
    initial_behaviour_state,
)
from maple_controller.modules.catalogue import ModuleProfile
from maple_controller.modules.conditions import condition_probability
from maple_controller.randomness import StepDraws, Stream, uniform_from_step_keys
from maple_controller.reference_model import SensorReadings
from maple_controller.software.behaviour_tree import BehaviourTree, NodeStatus, NodeType
from maple_controller.validation import BoolArray

StatusArray = NDArray[np.int8]

TREE_STREAMS = (Stream.CONDITION_PROBABILITY, Stream.ACTION_SUCCESS,
                Stream.EXPLORATION_TURN_STEPS)
"""The streams a tick draws on."""

_CONDITION, _ACTION = int(NodeType.CONDITION), int(NodeType.ACTION)
_CONDITION_STREAM, _SUCCESS_STREAM, _TURN_STREAM = TREE_STREAMS
# Plain ints and module names: reading an enum member is slow in hot loops (Python 3.11).


_SUCCESS, _FAILURE, _RUNNING = (int(status) for status in NodeStatus)


@dataclass(frozen=True, eq=False)
class TreeState:
    """What the trees of a batch remember between ticks.

    Attributes:
        memory: (B, M + 1, N) int64, the child index each memory node resumes from (0 for
            the other nodes).
        behaviour: (B, M + 1, N) behaviour state of each action node's own behaviour.
    """

    memory: IntArray
    behaviour: BehaviourState


@dataclass(frozen=True, eq=False)
class TickResolution:
    """The control flow of one tick, given the leaves' outcomes.

    Attributes:
        status: (B, N) int8 `NodeStatus` of each robot's root.
        ticked: (B, M + 1, N) bool, the nodes ticked (the sink column is meaningless).
        memory: (B, M + 1, N) int64, the memory after the tick.
    """

    status: StatusArray
    ticked: BoolArray
    memory: IntArray


def initial_tree_state(trees: CompiledTrees, num_robots: int) -> TreeState:
    """Return the state at the start of an episode: no memory, behaviours as after Init().

    Args:
        trees: the compiled batch.
        num_robots: N.

    Returns:
        A `TreeState` shaped (B, M + 1, N).
    """
    shape = (trees.num_episodes, trees.num_nodes, num_robots)
    return TreeState(np.zeros(shape, dtype=np.int64), initial_behaviour_state(shape))


def _child_slots(level: TreeLevel) -> IntArray:
    return np.arange(level.children.shape[1])[None, :, None]


def _start(level: TreeLevel, memory: IntArray) -> IntArray | int:
    """Return (L, 1, N) the first child each node of the level ticks (0 without memory)."""
    if not level.has_memory:
        return 0
    return np.where(level.remembers[:, None], memory[level.episode, level.node], 0)[:, None, :]


def _propagate(trees: CompiledTrees, memory: IntArray,
               last_child: list[IntArray] | None) -> BoolArray:
    """Mark the root and, level by level, children from `_start` up to `last_child`.

    With `last_child` None every child from the start on is marked (reachability).
    """
    marked = np.zeros(memory.shape, dtype=np.bool_)
    marked[:, 0, :] = True
    for index, level in enumerate(trees.levels):
        parent = marked[level.episode, level.node]
        last = (level.num_children[:, None] - 1 if last_child is None
                else last_child[index])
        slots = _child_slots(level)
        within = (slots >= _start(level, memory)) & (slots <= last[:, None, :])
        marked[level.episode[:, None], level.children] = parent[:, None, :] & within
    return marked


def reachable_nodes(trees: CompiledTrees, memory: IntArray) -> BoolArray:
    """Return the nodes a tick can reach whatever the leaves' outcomes.

    Args:
        trees: the compiled batch.
        memory: (B, M + 1, N) int64 memory before the tick.

    Returns:
        (B, M + 1, N) bool; a superset of the nodes `resolve_tick` ticks.
    """
    return _propagate(trees, memory, None)


def _invert(status: StatusArray) -> StatusArray:
    swapped = np.where(status == _SUCCESS, _FAILURE, _SUCCESS)
    return np.where(status == _RUNNING, status, swapped).astype(np.int8)


def _resolve_level(level: TreeLevel, status: StatusArray,
                   memory: IntArray) -> tuple[StatusArray, IntArray]:
    """Return (L, N) the status of each node of the level and the last child it ticks."""
    child = status[level.episode[:, None], level.children]
    carry = np.where(level.carries_on_success, _SUCCESS, _FAILURE).astype(np.int8)[:, None]
    slots = _child_slots(level)
    valid = (slots >= _start(level, memory)) & (slots < level.num_children[:, None, None])
    stops = valid & (child != carry[:, :, None])
    stopped = stops.any(axis=1)
    first = stops.argmax(axis=1)
    stop_status = np.take_along_axis(child, first[:, None, :], axis=1)[:, 0, :]
    result = np.where(stopped, stop_status, carry)
    if level.has_negation:
        result = np.where(level.negation[:, None], _invert(child[:, 0, :]), result)
    last = np.where(stopped, first, level.num_children[:, None] - 1)
    return result.astype(np.int8), last


def _leaf_status(trees: CompiledTrees, success: BoolArray) -> StatusArray:
    failed = np.where(trees.node_type == _CONDITION, _FAILURE, _RUNNING)[:, :, None]
    return np.where(success, _SUCCESS, failed).astype(np.int8)


def resolve_tick(trees: CompiledTrees, memory: IntArray, success: BoolArray) -> TickResolution:
    """Resolve one tick's control flow from the outcomes of the leaves.

    Args:
        trees: the compiled batch.
        memory: (B, M + 1, N) int64 memory before the tick.
        success: (B, M + 1, N) bool: at condition nodes, the condition fires; at action
            nodes, the action succeeds (only possible with rho > 0); ignored elsewhere.

    Returns:
        The root status, the nodes ticked and the new memory.
    """
    status = _leaf_status(trees, success)
    by_depth: dict[int, tuple[StatusArray, IntArray]] = {}
    for index in reversed(range(len(trees.levels))):
        level = trees.levels[index]
        by_depth[index] = _resolve_level(level, status, memory)
        status[level.episode, level.node] = by_depth[index][0]
    resolved = [by_depth[index] for index in range(len(trees.levels))]
    ticked = _propagate(trees, memory, [last for _, last in resolved])
    new_memory = memory.copy()
    for level, (result, last) in zip(trees.levels, resolved, strict=True):
        if not level.has_memory:
            continue
        remembered = ticked[level.episode, level.node] & level.remembers[:, None]
        updated = np.where(result == _RUNNING, last, 0)
        new_memory[level.episode, level.node] = np.where(
            remembered, updated, memory[level.episode, level.node])
    return TickResolution(status[:, 0, :], ticked, new_memory)




def leaf_success(trees: CompiledTrees, inputs: ModuleInputs, candidates: BoolArray,
                       draws: StepDraws, profile: ModuleProfile) -> BoolArray:
    """Return `leaf_success` with this step's draws keyed already (`TREE_STREAMS`)."""
    success = np.zeros(candidates.shape, dtype=np.bool_)
    episode, node = trees.conditions.episode, trees.conditions.node
    if node.size:
        probability = condition_probability(
            trees.module[episode, node][:, None], inputs.take(episode),
            trees.p[episode, node][:, None], trees.w[episode, node][:, None], profile)
        fired = uniform_from_step_keys(
            draws.keys_of(_CONDITION_STREAM)[episode], node[:, None]) < probability
        success[episode, node] = candidates[episode, node] & fired
    episode, node = trees.actions.episode, trees.actions.node
    rho = trees.success_probability[episode, node][:, None]
    if (rho > 0.0).any():
        draw = uniform_from_step_keys(draws.keys_of(_SUCCESS_STREAM)[episode], node[:, None])
        success[episode, node] = candidates[episode, node] & (draw < rho)
    return success


def _driver(trees: CompiledTrees, resolution: TickResolution) -> IntArray:
    """Return (B, N) the last action ticked where the root returned RUNNING, else -1."""
    ran = resolution.ticked & (trees.node_type == _ACTION)[:, :, None]
    nodes = np.arange(trees.num_nodes)[None, :, None]
    driver = np.where(ran, nodes, -1).max(axis=1)
    return np.where(resolution.status == _RUNNING, driver, -1)




def plan_actions(
    trees: CompiledTrees, inputs: ModuleInputs, resolution: TickResolution,
    state: BehaviourState, draws: StepDraws, profile: ModuleProfile,
) -> tuple[BehaviourCall, BehaviourState]:
    """Return `run_actions` as the (B, N) call of each robot's driver and the new state.

    The driver of each robot runs for the wheels (the caller runs the call); every
    exploration leaf runs for every robot for its state (the only behaviour with state),
    which a ticked one keeps. No driver (-1) reads the sink column: no behaviour, 0 wheels.
    """
    driver = _driver(trees, resolution)
    turn_keys = draws.keys_of(_TURN_STREAM)
    episodes = np.arange(trees.num_episodes)[:, None]
    robots = np.arange(driver.shape[1])
    call = BehaviourCall(trees.module[episodes, driver], trees.parameter[episodes, driver],
                         state.take((episodes, driver, robots)), turn_keys)
    turn_steps_left, turn_left = state.turn_steps_left.copy(), state.turn_left.copy()
    episode, node = trees.explorations.episode, trees.explorations.node
    if node.size:
        before = state.take((episode, node))
        explored = explore(inputs.take(episode), trees.parameter[episode, node][:, None],
                           before, uniform_from_step_keys(turn_keys[episode]), profile).state
        ran = resolution.ticked[episode, node]
        turn_steps_left[episode, node] = np.where(ran, explored.turn_steps_left,
                                                  before.turn_steps_left)
        turn_left[episode, node] = np.where(ran, explored.turn_left, before.turn_left)
    return call, BehaviourState(turn_steps_left, turn_left)






def plan_tick(trees: CompiledTrees, inputs: ModuleInputs, state: TreeState, draws: StepDraws,
              profile: ModuleProfile) -> tuple[BehaviourCall, TreeState]:
    """Return a tick up to its drivers' behaviours: their (B, N) call, and the new state.

    The wheels are the call's output (`run_behaviour_call`), which the caller may run
    together with other batches' calls.
    """
    candidates = reachable_nodes(trees, state.memory)
    success = leaf_success(trees, inputs, candidates, draws, profile)
    resolution = resolve_tick(trees, state.memory, success)
    call, behaviour = plan_actions(trees, inputs, resolution, state.behaviour, draws, profile)
    return call, TreeState(resolution.memory, behaviour)


@dataclass(frozen=True, eq=False)
class TreeExecutor(CompiledExecutor[CompiledTrees]):
    """The general tick behind the `Executor` protocol (any well-formed tree)."""

    streams: ClassVar[tuple[Stream, ...]] = TREE_STREAMS
    reads_sensors: ClassVar[bool] = False

    def initial_state(self, num_robots: int) -> TreeState:
        """Return `initial_tree_state` of the batch."""
        return initial_tree_state(self.compiled, num_robots)

    def plan(self, readings: SensorReadings | None, inputs: ModuleInputs, state: TreeState,
             draws: StepDraws | None, profile: ModuleProfile) -> StepPlan:
        """Plan one tick (`plan_tick`); see `Executor.plan`."""
        call, new_state = plan_tick(self.compiled, inputs, state, keyed(draws), profile)
        return StepPlan(call, lambda output: (ran(output).wheel_speeds_m_s, new_state))


def tree_executor(trees: Sequence[BehaviourTree]) -> Executor:
    """Compile a batch of trees, one per episode, for the tick that fits them.

    Trees all of Maple's own structure get Maple's short tick (`_maple_tick`), any other
    batch the general one: both give the same commands bit for bit.

    Args:
        trees: B well-formed trees.

    Returns:
        A `MapleTreeExecutor` or a `TreeExecutor`.
    """
    if all(map(has_maple_structure, trees)):
        return MapleTreeExecutor(compile_maple_trees(trees))
    return TreeExecutor(compile_trees(trees))
