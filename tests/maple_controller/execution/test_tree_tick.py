from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from maple_controller.execution.trees.compile import compile_trees
from maple_controller.execution.trees.tick import (
    initial_tree_state,
    reachable_nodes,
    resolve_tick,
    TickResolution,
)
from maple_controller.input_processing import ModuleInputs
from maple_controller.modules.behaviours import initial_behaviour_state
from maple_controller.modules.catalogue import AUTOMODE, Behaviour, Condition
from maple_controller.randomness import Stream, uniform
from maple_controller.software.behaviour_tree import (
    ActionNode,
    BehaviourTree,
    ConditionNode,
    Negation,
    NodeStatus,
    NodeType,
    Selector,
    SequenceStar,
    TreeArchitecture,
)
from oracles.modules import evaluate_condition, exploration
from oracles.tree_tick import tick
from support.executors import leaf_success, run_actions, tick_trees
from support.software import general_trees, maple_trees

STATUS = {status: status for status in NodeStatus}
ALWAYS = ConditionNode(Condition.FIXED_PROBABILITY, {'p': 1.0})
NEVER = ConditionNode(Condition.FIXED_PROBABILITY, {'p': 0.0})
STOP = ActionNode(Behaviour.STOP)
PHOTO = ActionNode(Behaviour.PHOTOTAXIS)
V = 0.12


def inputs_of(shape, floor=0.5, neighbours=0):
    def full(value, dtype=float):
        return np.full(shape, value, dtype=dtype)
    return ModuleInputs(
        proximity_value=full(0.0), proximity_angle_rad=full(0.0), light_value=full(0.0),
        light_angle_rad=full(0.0), floor=full(floor), neighbour_count=full(neighbours, np.int64),
        attraction_x=full(0.0), attraction_y=full(0.0))


def oracle_run(tree, scripts):
    """Tick `tree` with tree_tick once per script; a script maps a leaf path to its outcome."""
    memory, results, asked = {}, [], []
    for script in scripts:
        leaves = []

        def outcome(path, leaf, script=script, leaves=leaves):
            leaves.append(path)
            return script[path]
        result = tick(tree, memory, outcome)
        memory = result.memory
        results.append(result)
        asked.append(tuple(leaves))
    return results, asked


def vector_run(compiled, episode_scripts, num_robots):
    """Resolve the same ticks with the vectorised executor; robot r of episode e gets script
    episode_scripts[e][r][t] at tick t."""
    memory = initial_tree_state(compiled, num_robots).memory
    resolutions, reach = [], []
    for step in range(len(episode_scripts[0][0])):
        success = np.zeros(memory.shape, dtype=bool)
        for episode, robots in enumerate(episode_scripts):
            paths = compiled.paths[episode]
            for robot, scripts in enumerate(robots):
                for path, value in scripts[step].items():
                    node = paths.index(path)
                    decided = (compiled.node_type[episode, node] == NodeType.CONDITION
                               or compiled.success_probability[episode, node] > 0.0)
                    success[episode, node, robot] = value and decided
        reach.append(reachable_nodes(compiled, memory))
        resolution = resolve_tick(compiled, memory, success)
        memory = resolution.memory
        resolutions.append(resolution)
    return resolutions, reach


def leaf_paths(tree):
    compiled = compile_trees([tree])
    kinds = compiled.node_type[0]
    return [path for path, kind in zip(compiled.paths[0], kinds, strict=False)
            if kind in (NodeType.ACTION, NodeType.CONDITION)]


@st.composite
def scripted_batches(draw, trees):
    """A batch of 1-3 trees, 1-3 robots each, and per tick scripted outcomes of every leaf."""
    batch = draw(st.lists(trees, min_size=1, max_size=3))
    num_robots, num_ticks = draw(st.integers(1, 3)), draw(st.integers(1, 6))
    scripts = [[[{path: draw(st.booleans()) for path in leaf_paths(tree)}
                 for _ in range(num_ticks)] for _ in range(num_robots)] for tree in batch]
    return batch, scripts


def check_against_oracle(batch, scripts):
    compiled = compile_trees(batch)
    resolutions, reach = vector_run(compiled, scripts, len(scripts[0]))
    kinds = compiled.node_type
    for episode, tree in enumerate(batch):
        paths = compiled.paths[episode]
        for robot, robot_scripts in enumerate(scripts[episode]):
            expected, asked = oracle_run(tree, robot_scripts)
            for step, result in enumerate(expected):
                got: TickResolution = resolutions[step]
                assert got.status[episode, robot] == STATUS[result.status]
                ticked = got.ticked[episode, :len(paths), robot]
                actions = tuple(p for p, t, k in zip(paths, ticked, kinds[episode], strict=False)
                                if t and k == NodeType.ACTION)
                assert actions == result.actions
                decided = {p for p, t, k in zip(paths, ticked, kinds[episode], strict=False)
                           if t and k == NodeType.CONDITION}
                asked_conditions = {p for p in asked[step]
                                    if kinds[episode][paths.index(p)] == NodeType.CONDITION}
                assert decided == asked_conditions
                memory = {paths[j]: int(got.memory[episode, j, robot])
                          for j in range(len(paths)) if got.memory[episode, j, robot]}
                assert memory == dict(result.memory)
                for path in asked[step]:  # every leaf ticked was a candidate for evaluation
                    assert reach[step][episode, paths.index(path), robot]


@pytest.mark.parametrize('architecture', list(TreeArchitecture))
@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_vectorised_tick_equals_the_scalar_oracle_for_every_architecture(architecture, data):
    batch, scripts = data.draw(scripted_batches(maple_trees(architecture)))
    check_against_oracle(batch, scripts)


@settings(max_examples=150, deadline=None)
@given(scripted_batches(general_trees()))
def test_vectorised_tick_equals_the_scalar_oracle_for_general_trees_with_memory_nodes(case):
    check_against_oracle(*case)


def maple(*pairs):
    return BehaviourTree(SequenceStar(tuple(Selector(pair) for pair in pairs)))


def test_maple_tick_table_with_scripted_conditions():
    tree = maple((NEVER, STOP), (NEVER, PHOTO))
    c0, c1 = 'root.children[0].children[0]', 'root.children[1].children[0]'
    # tick 1: c0 false -> action 0 runs, root remembers child 0
    # tick 2: c0 true -> move on within the tick; c1 false -> action 1 runs, memory 1
    # tick 3: resume at child 1, c1 true -> all succeed: root SUCCESS (stop), memory 0
    # tick 4: restart at child 0
    scripts = [{c0: False, c1: True}, {c0: True, c1: False}, {c0: False, c1: True},
               {c0: False, c1: False}]
    compiled = compile_trees([tree])
    resolutions, _ = vector_run(compiled, [[scripts]], 1)
    statuses = [int(r.status[0, 0]) for r in resolutions]
    assert statuses == [NodeStatus.RUNNING, NodeStatus.RUNNING, NodeStatus.SUCCESS,
                        NodeStatus.RUNNING]
    assert [int(r.memory[0, 0, 0]) for r in resolutions] == [0, 1, 0, 0]


def test_each_action_node_updates_its_own_exploration_state():
    explore = ActionNode(Behaviour.EXPLORATION, {'rwm': 50})
    tree = maple((NEVER, explore))
    compiled = compile_trees([tree])
    state = initial_tree_state(compiled, 1)
    seeds, ids = np.array([3], dtype=np.uint64), np.zeros((1, 1), dtype=np.int64)
    obstacle = ModuleInputs(**{**inputs_of((1, 1)).__dict__,
                               'proximity_value': np.full((1, 1), 1.0)})
    wheels, state = tick_trees(compiled, obstacle, state, seeds, ids, 0, AUTOMODE)
    np.testing.assert_array_equal(wheels[0, 0], [V, V])  # detection step drives straight
    expected = exploration(obstacle, np.full((1, 1), 50.0), initial_behaviour_state((1, 1)),
                           seeds[:, None], ids, 0, AUTOMODE)
    node = compiled.paths[0].index('root.children[0].children[1]')
    assert state.behaviour.turn_steps_left[0, node, 0] == expected.state.turn_steps_left[0, 0]
    assert expected.state.turn_steps_left[0, 0] > 0


def test_the_root_returning_success_gives_zero_wheels():
    compiled = compile_trees([maple((ALWAYS, PHOTO))])
    state = initial_tree_state(compiled, 2)
    wheels, _ = tick_trees(compiled, inputs_of((1, 2)), state, np.array([1], dtype=np.uint64),
                           np.arange(2)[None], 0, AUTOMODE)
    np.testing.assert_array_equal(wheels, np.zeros((1, 2, 2)))


def test_the_last_action_ticked_drives_and_earlier_ones_still_run():
    # SP-like: action 0 always succeeds (rho 1), so the sequence* moves on to action 1.
    tree = BehaviourTree(SequenceStar((ActionNode(Behaviour.STOP, (), 1.0), PHOTO)))
    compiled = compile_trees([tree])
    state = initial_tree_state(compiled, 1)
    inputs = inputs_of((1, 1))
    seeds, ids = np.array([5], dtype=np.uint64), np.zeros((1, 1), dtype=np.int64)
    candidates = reachable_nodes(compiled, state.memory)
    success = leaf_success(compiled, inputs, candidates, seeds, ids, 0, AUTOMODE)
    resolution = resolve_tick(compiled, state.memory, success)
    assert resolution.ticked[0, 1:3, 0].tolist() == [True, True]
    wheels, _ = run_actions(compiled, inputs, resolution, state.behaviour, seeds, ids, 0,
                            AUTOMODE)
    np.testing.assert_array_equal(wheels[0, 0], [V, V])  # phototaxis, not stop


def test_conditions_are_keyed_by_node_index_and_match_the_module():
    cond = ConditionNode(Condition.BLACK_FLOOR, {'p': 0.5})
    tree = BehaviourTree(Selector((Negation(cond), STOP)))
    compiled = compile_trees([tree])
    inputs = inputs_of((1, 4), floor=0.0)
    seeds, ids = np.array([11], dtype=np.uint64), np.arange(4)[None]
    memory = initial_tree_state(compiled, 4).memory
    got = leaf_success(compiled, inputs, reachable_nodes(compiled, memory), seeds, ids, 9,
                       AUTOMODE)
    node = compiled.paths[0].index('root.children[0].child')
    expected = evaluate_condition(Condition.BLACK_FLOOR, inputs, np.full((1, 4), 0.5),
                                  np.zeros((1, 4)), seeds[:, None], ids, 9, node, AUTOMODE)
    np.testing.assert_array_equal(got[0, node], expected[0])


def test_action_success_draws_use_their_own_stream():
    tree = BehaviourTree(SequenceStar((ActionNode(Behaviour.STOP, (), 0.5), PHOTO)))
    compiled = compile_trees([tree])
    ids = np.arange(8)[None]
    seeds = np.array([2], dtype=np.uint64)
    memory = initial_tree_state(compiled, 8).memory
    got = leaf_success(compiled, inputs_of((1, 8)), reachable_nodes(compiled, memory), seeds,
                       ids, 4, AUTOMODE)
    expected = uniform(2, Stream.ACTION_SUCCESS, np.arange(8), 4, 1) < 0.5
    np.testing.assert_array_equal(got[0, 1], expected)
    assert not got[0, 2].any()  # rho = 0: never drawn, always RUNNING
