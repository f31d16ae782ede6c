from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from maple_controller.execution.controller import BatchController, make_controller
from maple_controller.execution.tables import CompileError
from maple_controller.execution.trees._maple_tick import driving_branch, MapleTreeExecutor
from maple_controller.execution.trees.compile import (
    compile_maple_trees,
    compile_trees,
    has_maple_structure,
)
from maple_controller.execution.trees.tick import TreeExecutor
from maple_controller.modules.catalogue import Behaviour, Condition, profile_by_name
from maple_controller.software.automode_string import parse_software
from maple_controller.software.behaviour_tree import (
    ActionNode,
    BehaviourTree,
    ConditionNode,
    Negation,
    Selector,
    SequenceStar,
)
from support.readings import synthetic_readings
from support.software import maple_trees

BT_EXAMPLE = ('--nroot 3 --nchildroot 1 --n0 0 --nchild0 2 --n00 6 --c00 5 --p00 0.26 '
              '--n01 5 --a01 1 --p01 0')

PROFILES = st.sampled_from(['automode', 'automode-bt-2018'])


def branch(condition=Condition.BLACK_FLOOR, behaviour=Behaviour.STOP):
    parameters = {'p': 0.5} if condition is not Condition.NEIGHBOUR_COUNT else {'p': 2, 'w': 3}
    action = {Behaviour.EXPLORATION: {'rwm': 5}}.get(behaviour, {})
    return Selector((ConditionNode(condition, parameters), ActionNode(behaviour, action)))


def negated_branch():
    """A branch of variant ND: its condition under a negation."""
    return Selector((Negation(ConditionNode(Condition.BLACK_FLOOR, {'p': 0.5})),
                     ActionNode(Behaviour.STOP)))


def test_maple_structure_is_told_apart_from_its_variants_and_general_trees():
    assert has_maple_structure(parse_software(BT_EXAMPLE))
    assert has_maple_structure(BehaviourTree(SequenceStar((branch(), branch()))))
    assert not has_maple_structure(BehaviourTree(SequenceStar((branch(), negated_branch()))))
    assert not has_maple_structure(BehaviourTree(Selector((branch(),))))
    with_rho = Selector((ConditionNode(Condition.BLACK_FLOOR, {'p': 0.5}),
                         ActionNode(Behaviour.STOP, {}, 0.5)))
    assert not has_maple_structure(BehaviourTree(SequenceStar((with_rho,))))


def test_the_branch_tables_hold_each_branch_with_its_preorder_node_index():
    trees = [BehaviourTree(SequenceStar((branch(Condition.WHITE_FLOOR, Behaviour.PHOTOTAXIS),
                                         branch(Condition.NEIGHBOUR_COUNT,
                                                Behaviour.EXPLORATION)))),
             parse_software(BT_EXAMPLE)]
    compiled = compile_maple_trees(trees)
    assert compiled.sink == 2
    assert compiled.num_branches.tolist() == [2, 1]
    assert compiled.condition_node.tolist() == [[2, 5], [2, 0]]
    assert compiled.condition.tolist() == [[int(Condition.WHITE_FLOOR),
                                            int(Condition.NEIGHBOUR_COUNT)],
                                           [int(Condition.FIXED_PROBABILITY), -1]]
    assert compiled.p.tolist() == [[0.5, 2.0], [0.26, 0.0]]
    assert compiled.w.tolist() == [[0.0, 3.0], [0.0, 0.0]]
    assert compiled.behaviour.tolist() == [[int(Behaviour.PHOTOTAXIS),
                                            int(Behaviour.EXPLORATION), -1],
                                           [int(Behaviour.STOP), -1, -1]]
    assert compiled.parameter.tolist() == [[0.0, 5.0, 0.0], [0.0, 0.0, 0.0]]


def test_compiling_a_tree_of_another_structure_names_its_episode():
    variant = BehaviourTree(SequenceStar((branch(), negated_branch())))
    with pytest.raises(CompileError, match=r"software\[1\]: expected a tree of Maple's structure"):
        compile_maple_trees([parse_software(BT_EXAMPLE), variant])


# One robot per row: (branches, memory, conditions fired) -> the branch it drives (3: the sink).
TICKS = [
    (3, 0, (False, False, False), 0),   # the first condition fails: its action runs
    (3, 0, (True, False, False), 1),    # a condition that fires moves the root on
    (3, 0, (True, True, False), 2),
    (3, 0, (True, True, True), 3),      # every branch succeeds: the root succeeds, no action
    (3, 1, (False, False, True), 1),    # the root resumes where it remembers, skipping 0
    (3, 2, (False, False, True), 3),    # resumed at the last branch, which succeeds
    (2, 1, (False, True, False), 3),    # the padding branch (2 of 2) is never driven
    (1, 0, (True, False, False), 3),
]


@pytest.mark.parametrize('count, memory, fired, expected', TICKS)
def test_the_driving_branch_follows_the_sequence_star_over_selectors(count, memory, fired,
                                                                     expected):
    trees = compile_maple_trees([
        BehaviourTree(SequenceStar(tuple(branch() for _ in range(count)))),
        BehaviourTree(SequenceStar((branch(), branch(), branch())))])
    driver = driving_branch(trees, np.array([[memory], [0]]),
                            np.array([np.array(fired)[:, None], np.ones((3, 1), bool)])
                            .transpose(1, 0, 2))  # (K, B, N)
    assert driver.tolist() == [[expected], [3]]


def general_and_maple_controllers(trees, profile, num_robots):
    profile_values = profile_by_name(profile)
    return (BatchController(TreeExecutor(compile_trees(trees)), profile_values, num_robots),
            BatchController(MapleTreeExecutor(compile_maple_trees(trees)), profile_values,
                            num_robots))


@settings(max_examples=25, deadline=None)
@given(st.lists(maple_trees(), min_size=1, max_size=4), PROFILES, st.integers(0, 2**32))
def test_the_short_tick_equals_the_general_tick_bit_for_bit(trees, profile, seed):
    assert all(map(has_maple_structure, trees))  # the short tick's precondition
    num_robots, steps = 5, 40
    seeds = [seed + 17 * index for index in range(len(trees))]
    general, short = general_and_maple_controllers(trees, profile, num_robots)
    general.reset(seeds)
    short.reset(seeds)
    for step, readings in enumerate(synthetic_readings(seed, len(trees), num_robots, steps)):
        expected, got = general.step(readings, step), short.step(readings, step)
        assert got.wheel_speeds().tobytes() == expected.wheel_speeds().tobytes()
        memory = general._started()[3].memory[:, 0, :]
        assert short._started()[3].memory.tolist() == memory.tolist()


def test_make_controller_gives_maple_trees_the_short_tick_and_other_trees_the_general_one():
    maple = parse_software(BT_EXAMPLE)
    variant = BehaviourTree(SequenceStar((negated_branch(),)))
    assert isinstance(make_controller([maple, maple], num_robots=2).executor, MapleTreeExecutor)
    assert isinstance(make_controller([maple, variant], num_robots=2).executor, TreeExecutor)
