"""Vectorised tick of trees of Maple's own structure over (B, N) robots.

Maple's trees (`TreeArchitecture.MAPLE`: a sequence* root over 1-4 selectors of (condition,
action), actions that never succeed) allow a tick far shorter than the general one of
`tick`, with the same result bit for bit:

- the root resumes at the branch it remembers, m; a branch whose condition fires
  returns SUCCESS and the root moves on; the first branch k >= m whose condition does not
  fire ticks its action, which returns RUNNING: the root returns RUNNING and remembers k;
- if every branch from m on succeeds, the root returns SUCCESS, forgets (m = 0), and the
  robot stops for the step (no action ticked: it drives the sink column).

So one tick ticks at most one action, the driver, whose behaviour gives the wheels and is
the only behaviour whose state may change. Every condition of the batch is evaluated for
every robot in one table-driven pass, with the draw keyed by its node index (preorder) as
in `tick`, so a condition's outcome does not depend on whether it is ticked.

Branch-by-robot arrays are shaped (B, K + 1, N): episode, branch (the last column the sink
of `CompiledMapleTrees`), robot.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from maple_controller.execution.executor import CompiledExecutor, keyed, ran, StepPlan
from maple_controller.execution.tables import IntArray
from maple_controller.execution.trees.compile import CompiledMapleTrees
from maple_controller.input_processing import ModuleInputs
from maple_controller.modules.behaviours import (
    BehaviourCall,
    BehaviourOutput,
    BehaviourState,
    initial_behaviour_state,
)
from maple_controller.modules.catalogue import ModuleProfile
from maple_controller.modules.conditions import condition_probability
from maple_controller.randomness import StepDraws, Stream, uniform_from_step_keys
from maple_controller.reference_model import SensorReadings
from maple_controller.validation import BoolArray

MAPLE_TREE_STREAMS = (Stream.CONDITION_PROBABILITY, Stream.EXPLORATION_TURN_STEPS)
"""The streams a tick draws on (Maple's actions never succeed: no success draws)."""

_CONDITION_STREAM, _TURN_STREAM = MAPLE_TREE_STREAMS


@dataclass(frozen=True, eq=False)
class MapleTreeState:
    """What the Maple trees of a batch remember between ticks.

    Attributes:
        memory: (B, N) int64, the branch each robot's root resumes from.
        behaviour: (B, K + 1, N) behaviour state of each branch's action (the sink column's
            is meaningless).
    """

    memory: IntArray
    behaviour: BehaviourState


def initial_maple_tree_state(trees: CompiledMapleTrees, num_robots: int) -> MapleTreeState:
    """Return the state at the start of an episode: no memory, behaviours as after Init().

    Args:
        trees: the compiled batch.
        num_robots: N.

    Returns:
        A `MapleTreeState`.
    """
    shape = (trees.num_episodes, num_robots)
    return MapleTreeState(np.zeros(shape, dtype=np.int64),
                          initial_behaviour_state((shape[0], trees.sink + 1, shape[1])))


def fired_conditions(trees: CompiledMapleTrees, inputs: ModuleInputs, draws: StepDraws,
                     profile: ModuleProfile) -> BoolArray:
    """Return (K, B, N) whether each branch's condition fires for each robot this step.

    Branch-major, so that the (B, N) inputs and draw keys broadcast as they are.

    Args:
        trees: the compiled batch.
        inputs: (B, N) module inputs of this step.
        draws: this step's draws on `MAPLE_TREE_STREAMS`.
        profile: the module profile.
    """
    probability = condition_probability(
        trees.condition.T[:, :, None], inputs, trees.p.T[:, :, None], trees.w.T[:, :, None],
        profile)
    draw = uniform_from_step_keys(draws.keys_of(_CONDITION_STREAM),
                                  trees.condition_node.T[:, :, None])
    return draw < probability


def driving_branch(trees: CompiledMapleTrees, memory: IntArray, fired: BoolArray) -> IntArray:
    """Return (B, N) the branch whose action each robot ticks, or the sink if its root succeeds.

    Args:
        trees: the compiled batch.
        memory: (B, N) int64, the branch each root resumes from.
        fired: (K, B, N) bool, from `fired_conditions`.
    """
    branches = np.arange(trees.sink)[:, None, None]
    stops = (branches >= memory) & (branches < trees.num_branches[:, None]) & ~fired
    return np.where(stops.any(axis=0), stops.argmax(axis=0), trees.sink)


def plan_maple_tick(trees: CompiledMapleTrees, inputs: ModuleInputs, state: MapleTreeState,
                    draws: StepDraws, profile: ModuleProfile
                    ) -> tuple[BehaviourCall, IntArray]:
    """Return a tick up to its driver's behaviour: the (B, N) call, and the driving branch.

    The wheels are the call's output (`run_behaviour_call`); `finish_maple_tick` turns that
    output and the driving branch into the new state.
    """
    driver = driving_branch(trees, state.memory, fired_conditions(trees, inputs, draws, profile))
    rows = _driver_rows(trees, driver)
    cells = _driver_cells(rows)
    behaviour = state.behaviour
    call = BehaviourCall(np.take(trees.behaviour, rows), np.take(trees.parameter, rows),
                         BehaviourState(np.take(behaviour.turn_steps_left, cells),
                                        np.take(behaviour.turn_left, cells)),
                         draws.keys_of(_TURN_STREAM))
    return call, driver


def _driver_rows(trees: CompiledMapleTrees, driver: IntArray) -> IntArray:
    """Return the flat index of (b, driver[b, n]) in the (B, K + 1) branch tables."""
    return np.arange(trees.num_episodes)[:, None] * (trees.sink + 1) + driver


def _driver_cells(rows: IntArray) -> IntArray:
    """Return the flat index of (b, driver[b, n], n) in the (B, K + 1, N) behaviour states.

    From the (B, N) `_driver_rows`. Flat indices and `numpy.take`: several times faster than
    indexing by three arrays.
    """
    return rows * rows.shape[1] + np.arange(rows.shape[1])


def finish_maple_tick(trees: CompiledMapleTrees, state: MapleTreeState, driver: IntArray,
                      output: BehaviourOutput) -> MapleTreeState:
    """Return the state after a tick: the root remembers its driver, which keeps its new state.

    Args:
        trees: the compiled batch.
        state: the state before the tick.
        driver: (B, N) int64, from `plan_maple_tick`.
        output: the driver's behaviour output (its state for the next tick).
    """
    cells = _driver_cells(_driver_rows(trees, driver))
    turn_steps_left = state.behaviour.turn_steps_left.copy()
    turn_left = state.behaviour.turn_left.copy()
    turn_steps_left.reshape(-1)[cells] = output.state.turn_steps_left  # views of the copies
    turn_left.reshape(-1)[cells] = output.state.turn_left
    memory = np.where(driver == trees.sink, 0, driver)
    return MapleTreeState(memory, BehaviourState(turn_steps_left, turn_left))


@dataclass(frozen=True, eq=False)
class MapleTreeExecutor(CompiledExecutor[CompiledMapleTrees]):
    """Maple's short tick behind the `Executor` protocol (trees of Maple's own structure)."""

    streams: ClassVar[tuple[Stream, ...]] = MAPLE_TREE_STREAMS
    reads_sensors: ClassVar[bool] = False

    def initial_state(self, num_robots: int) -> MapleTreeState:
        """Return `initial_maple_tree_state` of the batch."""
        return initial_maple_tree_state(self.compiled, num_robots)

    def plan(self, readings: SensorReadings | None, inputs: ModuleInputs,
             state: MapleTreeState, draws: StepDraws | None, profile: ModuleProfile
             ) -> StepPlan:
        """Plan one tick (`plan_maple_tick`); see `Executor.plan`."""
        call, driver = plan_maple_tick(self.compiled, inputs, state, keyed(draws), profile)
        return StepPlan(call, lambda output: (
            ran(output).wheel_speeds_m_s,
            finish_maple_tick(self.compiled, state, driver, ran(output))))
