from __future__ import annotations

from hypothesis import given, settings
import pytest

from maple_controller.modules.catalogue import Behaviour, Condition
from maple_controller.software.behaviour_tree import (
    ActionNode,
    BehaviourTree,
    ConditionNode,
    describe,
    Negation,
    node_type,
    NodeStatus,
    NodeType,
    Selector,
    SelectorStar,
    Sequence,
    SequenceStar,
    TreeArchitecture,
    TreeError,
    validate,
)
from maple_controller.software.parameters import SoftwareError
from oracles.tree_tick import tick
from support.software import maple_trees, SHAPES

S, F, R = NodeStatus.SUCCESS, NodeStatus.FAILURE, NodeStatus.RUNNING
BLACK = ConditionNode(Condition.BLACK_FLOOR, {'p': 1.0})
WHITE = ConditionNode(Condition.WHITE_FLOOR, {'p': 1.0})
EXPLORE = ActionNode(Behaviour.EXPLORATION, {'rwm': 5})
STOP = ActionNode(Behaviour.STOP)
PHOTO = ActionNode(Behaviour.PHOTOTAXIS)


def maple(*pairs, root=SequenceStar, branch=Selector):
    return BehaviourTree(root(tuple(branch(pair) for pair in pairs)))


# Construction and parameters ----------------------------------------------------------------

def test_parameters_are_stored_in_catalogue_order_as_floats():
    node = ConditionNode(Condition.NEIGHBOUR_COUNT, {'w': 2, 'p': 3})
    assert node.parameters == (('p', 3.0), ('w', 2.0))
    assert node == ConditionNode(Condition.NEIGHBOUR_COUNT, (('p', 3), ('w', 2.0)))


@pytest.mark.parametrize('build, message', [
    (lambda: ActionNode(Behaviour.EXPLORATION, {'rwm': 0}),
     'exploration: parameter rwm: expected an integer in 1-100, got 0'),
    (lambda: ActionNode(Behaviour.EXPLORATION, {'rwm': 4.5}),
     'exploration: parameter rwm: expected an integer in 1-100, got 4.5'),
    (lambda: ActionNode(Behaviour.EXPLORATION), 'exploration: missing parameter rwm'),
    (lambda: ActionNode(Behaviour.STOP, {'rwm': 3}), "stop: unknown parameter 'rwm'"),
    (lambda: ActionNode(Behaviour.ATTRACTION, {'att': 5.5}),
     'attraction: parameter att: expected a real in [1, 5], got 5.5'),
    (lambda: ActionNode(Behaviour.STOP, (), 1.5),
     'stop: success probability: expected a real in [0, 1], got 1.5'),
    (lambda: ConditionNode(Condition.NEIGHBOUR_COUNT, {'p': 3, 'w': 21}),
     'neighbour_count: parameter w: expected a real in [0, 20], got 21'),
    (lambda: ConditionNode(Condition.GRAY_FLOOR, {'p': True}),
     'gray_floor: parameter p: expected a real in [0, 1], got True'),
    (lambda: ConditionNode(Condition.FIXED_PROBABILITY, {'p': float('nan')}),
     'fixed_probability: parameter p'),
    (lambda: ActionNode(0, ()), 'expected a Behaviour, got 0'),
])
def test_leaves_reject_parameters_outside_the_catalogue_naming_module_and_parameter(
        build, message):
    with pytest.raises(SoftwareError, match='^' + message.replace('[', r'\[').replace(
            ']', r'\]').replace('(', r'\(').replace(')', r'\)')):
        build()


def test_malformed_trees_name_the_node_at_fault():
    with pytest.raises(TreeError, match=r'^root\.children\[1\]: selector needs a non-empty'):
        BehaviourTree(SequenceStar((Selector((BLACK, STOP)), Selector(()))))
    with pytest.raises(TreeError, match=r'^root\.children\[0\]\.child: expected a tree node'):
        BehaviourTree(Sequence((Negation('black'),)))
    with pytest.raises(TreeError, match=r'^root: selector\* needs a non-empty tuple'):
        BehaviourTree(SelectorStar([BLACK]))


def test_node_types_carry_the_bt_config_codes():
    nodes = [Selector((STOP,)), SelectorStar((STOP,)), Sequence((STOP,)), SequenceStar((STOP,)),
             Negation(BLACK), STOP, BLACK]
    assert [int(node_type(node)) for node in nodes] == list(range(7))
    assert [describe(node) for node in nodes] == [
        'selector', 'selector*', 'sequence', 'sequence*', 'negation', 'action stop',
        'condition black_floor']
    assert node_type(nodes[0]) is NodeType.SELECTOR


# Architectures ------------------------------------------------------------------------------

@pytest.mark.parametrize('architecture', list(TreeArchitecture), ids=lambda a: a.value)
def test_every_generated_tree_of_an_architecture_is_valid_for_it(architecture):
    @settings(max_examples=40, deadline=None)
    @given(maple_trees(architecture))
    def check(tree):
        validate(tree, architecture)
    check()


@settings(max_examples=40, deadline=None)
@given(maple_trees(TreeArchitecture.MAPLE))
def test_a_maple_tree_is_valid_for_the_variants_that_extend_maple(tree):
    for architecture in (TreeArchitecture.ND, TreeArchitecture.FL, TreeArchitecture.CA_CC,
                         TreeArchitecture.SP):
        validate(tree, architecture)
    with pytest.raises(TreeError, match=r'^root: expected selector\*, got sequence\*$'):
        validate(tree, TreeArchitecture.ICFN)


CASES = [
    (TreeArchitecture.MAPLE, maple((BLACK, STOP), (WHITE, STOP), (BLACK, BLACK)),
     'root.children[2].children[1]: expected an action, got condition black_floor'),
    (TreeArchitecture.MAPLE, maple((STOP, BLACK)),
     'root.children[0].children[0]: expected a condition, got action stop'),
    (TreeArchitecture.MAPLE, maple(*[(BLACK, STOP)] * 5), 'root: expected 1-4 children, got 5'),
    (TreeArchitecture.MAPLE, maple((BLACK, WHITE, STOP)),
     'root.children[0]: expected 2 children, got 3'),
    (TreeArchitecture.MAPLE, maple((BLACK, STOP), root=SelectorStar),
     'root: expected sequence*, got selector*'),
    (TreeArchitecture.MAPLE, maple((BLACK, STOP), branch=Sequence),
     'root.children[0]: expected selector, got sequence'),
    (TreeArchitecture.MAPLE, maple((Negation(BLACK), STOP)),
     'root.children[0].children[0]: expected a condition, got negation'),
    (TreeArchitecture.MAPLE, maple((BLACK, ActionNode(Behaviour.STOP, (), 0.5))),
     'root.children[0].children[1]: expected success probability 0 (only variant SP tunes '
     'it), got 0.5'),
    (TreeArchitecture.ICFN, maple((BLACK, STOP), root=SelectorStar),
     'root.children[0]: expected sequence, got selector'),
    (TreeArchitecture.ND, maple((Negation(STOP), STOP)),
     'root.children[0].children[0].child: expected a condition, got action stop'),
    (TreeArchitecture.ND, maple((BLACK, Negation(BLACK))),
     'root.children[0].children[1]: expected an action, got negation'),
    (TreeArchitecture.FL, maple((Negation(BLACK), STOP)),
     'root.children[0].children[0]: expected a condition or an action, got negation'),
    (TreeArchitecture.CA_CC, maple((STOP, BLACK)),
     'root.children[0].children[0]: expected a condition, got action stop'),
    (TreeArchitecture.SP, maple((BLACK, SequenceStar((STOP,)))),
     'root.children[0].children[1]: expected an action, got sequence*'),
]


@pytest.mark.parametrize('architecture, tree, message', CASES,
                         ids=[f'{c[0].value}-{i}' for i, c in enumerate(CASES)])
def test_validate_names_the_node_at_fault_and_what_was_expected(architecture, tree, message):
    with pytest.raises(TreeError) as raised:
        validate(tree, architecture)
    assert str(raised.value) == message
    assert raised.value.path == message.split(':')[0]


def test_variants_accept_what_maple_rejects():
    validate(maple((Negation(BLACK), STOP)), TreeArchitecture.ND)
    validate(maple((STOP, STOP), (BLACK, BLACK)), TreeArchitecture.FL)
    validate(maple((BLACK, WHITE)), TreeArchitecture.CA_CC)
    validate(maple((BLACK, ActionNode(Behaviour.STOP, (), 0.3))), TreeArchitecture.SP)
    validate(maple((BLACK, STOP), root=SelectorStar, branch=Sequence), TreeArchitecture.ICFN)
    assert set(SHAPES) == set(TreeArchitecture)


# Tick tables (facts a.3) --------------------------------------------------------------------

def run(tree, script):
    """Tick once per row of `script` ({leaf path: outcome}); return (status, actions) rows."""
    memory, rows = {}, []
    for outcomes in script:
        result = tick(tree, memory, lambda path, leaf, o=outcomes: o[path])
        memory = result.memory
        rows.append((result.status, result.actions))
    return rows


def test_selector_has_no_memory():
    tree = BehaviourTree(Selector((BLACK, PHOTO, STOP)))
    c, a = 'root.children[0]', 'root.children[1]'
    assert run(tree, [{c: False}, {c: True}, {c: False}]) == [
        (R, (a,)),  # tick 1: condition fails, phototaxis runs
        (S, ()),    # tick 2: condition succeeds: the selector succeeds at child 0
        (R, (a,)),  # tick 3: from child 0 again
    ]


def test_selector_star_resumes_at_the_running_child():
    tree = BehaviourTree(SelectorStar((BLACK, PHOTO)))
    c, a = 'root.children[0]', 'root.children[1]'
    assert run(tree, [{c: False}, {c: True}]) == [
        (R, (a,)),  # tick 1: condition fails, action runs and is remembered
        (R, (a,)),  # tick 2: the condition is not ticked again (it would succeed)
    ]


def test_selector_star_restarts_after_success_and_after_failure():
    tree = BehaviourTree(SelectorStar((BLACK, Sequence((WHITE, PHOTO)))))
    c0, c1, a = 'root.children[0]', 'root.children[1].children[0]', 'root.children[1].children[1]'
    assert run(tree, [{c0: False, c1: True}, {c1: False}, {c0: True}]) == [
        (R, (a,)),  # tick 1: black fails, white holds, phototaxis runs: remember child 1
        (F, ()),    # tick 2: resume at child 1: white fails, all failed: restart at 0
        (S, ()),    # tick 3: black is ticked again and succeeds
    ]


def test_sequence_has_no_memory():
    tree = BehaviourTree(Sequence((BLACK, PHOTO)))
    c, a = 'root.children[0]', 'root.children[1]'
    assert run(tree, [{c: True}, {c: False}]) == [
        (R, (a,)),  # tick 1: condition holds, action runs
        (F, ()),    # tick 2: the condition is ticked again, fails
    ]


def test_sequence_star_resumes_and_restarts_on_failure_and_success():
    tree = BehaviourTree(SequenceStar((BLACK, Selector((WHITE, PHOTO)))))
    c0, c1, a = 'root.children[0]', 'root.children[1].children[0]', 'root.children[1].children[1]'
    assert run(tree, [{c0: True, c1: False}, {c1: False}, {c1: True}, {c0: False}]) == [
        (R, (a,)),  # tick 1: black holds, white fails, phototaxis runs: remember child 1
        (R, (a,)),  # tick 2: resumes at child 1; black is not ticked
        (S, ()),    # tick 3: white holds: all succeeded, robot stops, restart at 0
        (F, ()),    # tick 4: black ticked again, fails
    ]


def test_negation_swaps_success_and_failure_and_keeps_running():
    c = 'root.children[0].child'
    tree = BehaviourTree(Sequence((Negation(BLACK),)))
    assert run(tree, [{c: True}, {c: False}]) == [(F, ()), (S, ())]
    assert run(BehaviourTree(Sequence((Negation(PHOTO),))), [{}]) == [
        (R, ('root.children[0].child',))]


def test_actions_only_run_unless_they_have_a_success_probability():
    asked = []
    tree = BehaviourTree(Sequence((STOP, ActionNode(Behaviour.STOP, (), 0.5))))
    result = tick(tree, {}, lambda path, leaf: asked.append(path) or True)
    assert (result.status, asked) == (R, [])  # rho = 0: RUNNING, outcome not consulted
    tree = BehaviourTree(Sequence((ActionNode(Behaviour.STOP, (), 0.5), PHOTO)))
    result = tick(tree, {}, lambda path, leaf: True)
    assert (result.status, result.actions) == (R, ('root.children[0]', 'root.children[1]'))


def test_maple_semantics_of_facts_a3():
    tree = maple((BLACK, EXPLORE), (WHITE, PHOTO))
    c0, a0 = 'root.children[0].children[0]', 'root.children[0].children[1]'
    c1, a1 = 'root.children[1].children[0]', 'root.children[1].children[1]'
    assert run(tree, [{c0: False}, {c0: True, c1: False}, {c1: False}, {c1: True},
                      {c0: False}]) == [
        (R, (a0,)),  # tick 1: black false: exploration runs, child 0 remembered
        (R, (a1,)),  # tick 2: black true: move on within the tick; white false: phototaxis
        (R, (a1,)),  # tick 3: resume at child 1; black is not ticked
        (S, ()),     # tick 4: every condition true: the robot stops this step
        (R, (a0,)),  # tick 5: restart at child 0
    ]


def test_icfn_runs_an_action_while_its_condition_holds():
    tree = maple((BLACK, EXPLORE), (WHITE, PHOTO), root=SelectorStar, branch=Sequence)
    c0, a0 = 'root.children[0].children[0]', 'root.children[0].children[1]'
    c1, a1 = 'root.children[1].children[0]', 'root.children[1].children[1]'
    assert run(tree, [{c0: True}, {c0: True}, {c0: False, c1: True}, {c1: False},
                      {c0: False, c1: False}]) == [
        (R, (a0,)),  # tick 1: black true: exploration runs, branch 0 remembered
        (R, (a0,)),  # tick 2: branch 0 again; its sequence re-ticks black, still true
        (R, (a1,)),  # tick 3: black false: branch 0 fails, white true: phototaxis
        (F, ()),     # tick 4: resume at branch 1 (black not ticked): white false: stop
        (F, ()),     # tick 5: restart at branch 0: nothing holds: stop
    ]


def test_nd_negation_runs_the_action_until_the_floor_is_no_longer_black():
    tree = maple((Negation(BLACK), EXPLORE))
    c = 'root.children[0].children[0].child'
    assert run(tree, [{c: True}, {c: False}]) == [
        (R, ('root.children[0].children[1]',)),  # black: not black fails: explore
        (S, ()),                                  # off black: branch succeeds, robot stops
    ]


def test_fl_left_action_is_a_dead_end():
    tree = maple((EXPLORE, BLACK), (WHITE, STOP))
    assert run(tree, [{}, {}]) == [(R, ('root.children[0].children[0]',))] * 2


def test_ca_cc_condition_pairs_are_disjunctions():
    tree = maple((BLACK, WHITE), (WHITE, PHOTO))
    c0, c1 = 'root.children[0].children[0]', 'root.children[0].children[1]'
    c2, a = 'root.children[1].children[0]', 'root.children[1].children[1]'
    assert run(tree, [{c0: False, c1: False}, {c0: False, c1: True, c2: False}]) == [
        (F, ()),    # neither condition: the branch fails, so does the root: stop
        (R, (a,)),  # the second condition suffices to move on
    ]


def test_sp_a_succeeding_action_moves_on_within_the_tick():
    tree = maple((BLACK, ActionNode(Behaviour.EXPLORATION, {'rwm': 5}, 0.5)), (WHITE, PHOTO))
    c0, a0 = 'root.children[0].children[0]', 'root.children[0].children[1]'
    c1, a1 = 'root.children[1].children[0]', 'root.children[1].children[1]'
    assert run(tree, [{c0: False, a0: False}, {c0: False, a0: True, c1: False}]) == [
        (R, (a0,)),      # tick 1: exploration runs and does not succeed
        (R, (a0, a1)),   # tick 2: it succeeds, the next branch runs phototaxis too
    ]
