from __future__ import annotations

import re

from hypothesis import given, settings
from hypothesis import strategies as st
import pytest

from maple_controller.modules.catalogue import Behaviour, Condition
from maple_controller.software.automode_string import (
    AutomodeStringError,
    format_behaviour_tree,
    format_neural_network,
    format_software,
    format_state_machine,
    parse_behaviour_tree,
    parse_neural_network,
    parse_software,
    parse_state_machine,
)
from maple_controller.software.behaviour_tree import (
    ActionNode,
    BehaviourTree,
    ConditionNode,
    Negation,
    Selector,
    SequenceStar,
    TreeArchitecture,
    validate,
)
from maple_controller.software.neural_network import NeuralNetwork
from maple_controller.software.parameters import SoftwareError
from maple_controller.software.state_machine import StateMachine
from support.software import (
    any_maple_trees,
    any_software,
    general_trees,
    neural_networks,
    state_machines,
)

# facts c.3
FSM_EXAMPLE = ('--nstates 2 --s0 0 --rwm0 4 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.57 --s1 2 --n1 1 '
               '--n1x0 0 --c1x0 2 --p1x0 0.57')
BT_EXAMPLE = ('--nroot 3 --nchildroot 1 --n0 0 --nchild0 2 --n00 6 --c00 5 --p00 0.26 --n01 5 '
              '--a01 1 --p01 0')


def test_the_fsm_example_means_what_facts_c3_says():
    machine = parse_state_machine(FSM_EXAMPLE)
    explore, photo = machine.states
    assert (explore.behaviour, explore.parameters) == (Behaviour.EXPLORATION, (('rwm', 4.0),))
    assert [(t.condition, t.parameters, t.target) for t in explore.transitions] == [
        (Condition.BLACK_FLOOR, (('p', 0.57),), 1)]
    assert photo.behaviour is Behaviour.PHOTOTAXIS
    assert [(t.condition, t.target) for t in photo.transitions] == [(Condition.WHITE_FLOOR, 0)]


def test_the_bt_example_means_what_facts_c3_says():
    tree = parse_behaviour_tree(BT_EXAMPLE)
    assert tree == BehaviourTree(SequenceStar((Selector((
        ConditionNode(Condition.FIXED_PROBABILITY, {'p': 0.26}), ActionNode(Behaviour.STOP))),)))
    validate(tree, TreeArchitecture.MAPLE)


@pytest.mark.parametrize('text', [FSM_EXAMPLE, BT_EXAMPLE])
def test_printing_the_parsed_examples_gives_them_back(text):
    software = parse_software(text)
    assert format_software(software, with_switch=False) == text
    switch = '--fsm-config' if text.startswith('--nstates') else '--bt-config'
    assert format_software(parse_software(f'{switch} {text}')) == f'{switch} {text}'


def test_issue_5_a_state_without_its_transition_count_has_no_transitions():
    # the reference builder looks `--n{i}` up and skips the transitions when it is absent;
    # the ARGoS fidelity set's aggregation dummy relies on it (explore, then stop for good)
    dummy = '--nstates 2 --s0 0 --rwm0 50 --n0 1 --n0x0 0 --c0x0 0 --p0x0 1 --s1 1'
    machine = parse_state_machine(dummy)
    assert [len(state.transitions) for state in machine.states] == [1, 0]
    assert machine.states[1].behaviour is Behaviour.STOP
    assert format_state_machine(machine, with_switch=False) == dummy
    with pytest.raises(AutomodeStringError, match="token 16 '--n1x0': expected end of string"):
        parse_state_machine(dummy + ' --n1x0 0 --c1x0 5 --p1x0 0')


def test_the_2018_format_is_converted_to_the_canonical_form():
    old = '--rootnode 0 --nchildsroot 1 --n0 0 --nc0 1 --c0x0 5 --p0x0 0.26 --a0 1'
    assert format_behaviour_tree(parse_behaviour_tree(old), with_switch=False) == BT_EXAMPLE
    old = ('--bt-config --rootnode 0 --nchildsroot 2 --n0 0 --nc0 1 --c0x0 3 --p0x0 4 '
           '--w0x0 2.5 --a0 0 --rwm0 12 --n1 0 --nc1 2 --c1x0 0 --p1x0 0.1 --c1x1 2 '
           '--p1x1 0.9 --a1 4 --att1 3.25')
    assert format_behaviour_tree(parse_behaviour_tree(old)) == (
        '--bt-config --nroot 3 --nchildroot 2 --n0 0 --nchild0 2 --n00 6 --c00 3 --p00 4 '
        '--w00 2.5 --n01 5 --a01 0 --rwm01 12 --p01 0 --n1 0 --nchild1 3 --n10 6 --c10 0 '
        '--p10 0.1 --n11 6 --c11 2 --p11 0.9 --n12 5 --a12 4 --att12 3.25 --p12 0')


def test_a_negation_is_written_as_a_node_with_one_child():
    tree = BehaviourTree(SequenceStar((Selector((
        Negation(ConditionNode(Condition.GRAY_FLOOR, {'p': 1})), ActionNode(Behaviour.STOP))),)))
    text = format_behaviour_tree(tree, with_switch=False)
    assert text == ('--nroot 3 --nchildroot 1 --n0 0 --nchild0 2 --n00 4 --nchild00 1 '
                    '--n000 6 --c000 1 --p000 1 --n01 5 --a01 1 --p01 0')
    assert parse_behaviour_tree(text) == tree


def test_the_evostick_string_lists_the_50_weights_in_order():
    network = NeuralNetwork(tuple(k / 10 for k in range(-25, 25)))
    text = format_neural_network(network)
    assert text.startswith('--nn-config --ninputs 24 --noutputs 2 --weights -2.5 -2.4 ')
    assert len(text.split()) == 6 + 50
    assert parse_neural_network(text) == network == parse_software(text)


@settings(max_examples=60, deadline=None)
@given(any_software(), st.booleans())
def test_every_valid_software_round_trips_through_its_string(software, with_switch):
    text = format_software(software, with_switch)
    assert parse_software(text) == software
    assert format_software(parse_software(text), with_switch) == text


@settings(max_examples=30, deadline=None)
@given(any_maple_trees())
def test_every_maple_variant_round_trips(tree):
    assert parse_behaviour_tree(format_behaviour_tree(tree)) == tree


@settings(max_examples=40, deadline=None)
@given(st.one_of(state_machines(), any_maple_trees(), general_trees(), neural_networks()),
       st.data())
def test_deleting_any_token_of_a_valid_string_is_rejected(software, data):
    tokens = format_software(software, with_switch=False).split()
    index = data.draw(st.integers(0, len(tokens) - 1))
    with pytest.raises(AutomodeStringError):
        parse_software(' '.join(tokens[:index] + tokens[index + 1:]))


@settings(max_examples=40, deadline=None)
@given(st.one_of(state_machines(), any_maple_trees(), neural_networks()), st.data())
def test_every_strict_prefix_of_a_valid_string_is_rejected(software, data):
    tokens = format_software(software, with_switch=False).split()
    end = data.draw(st.integers(0, len(tokens) - 1))
    if isinstance(software, StateMachine) and tokens[end] == f'--n{len(software.states) - 1}':
        # issue 5: cut before the last state's `--n{i}`, that state has no transitions
        assert parse_software(' '.join(tokens[:end])).states[-1].transitions == ()
        return
    with pytest.raises(AutomodeStringError) as raised:
        parse_software(' '.join(tokens[:end]))
    assert raised.value.token is None or end == 0


@settings(max_examples=40, deadline=None)
@given(state_machines().filter(lambda m: len(m.states) > 1), st.data())
def test_every_transition_target_beyond_n_minus_2_is_rejected(machine, data):
    tokens = format_state_machine(machine, with_switch=False).split()
    targets = [i + 1 for i, token in enumerate(tokens) if re.fullmatch(r'--n\d+x\d+', token)]
    index = data.draw(st.sampled_from(targets))
    tokens[index] = str(data.draw(st.integers(len(machine.states) - 1, 9)))
    with pytest.raises(AutomodeStringError) as raised:
        parse_state_machine(' '.join(tokens))
    assert raised.value.index == index and raised.value.token == tokens[index]
    assert 'at most N-2' in raised.value.expected


def rejected(text):
    with pytest.raises(AutomodeStringError) as raised:
        parse_software(text)
    return str(raised.value)


@pytest.mark.parametrize('text, message', [
    ('--nstates 2 --s0 0 --rwm0 4 --n0 1 --n0x0 1 --c0x0 0 --p0x0 0.5',
     "token 9 '1': expected target of transition 0x0 (an index among the other states, at "
     "most N-2), an integer in 0-0"),
    ('--nstates 5', "token 1 '5': expected number of states, an integer in 1-4"),
    ('--nstates 1 --s0 6', "token 3 '6': expected behaviour code, an integer in 0-5"),
    ('--nstates 1 --s0 0 --att0 4', "token 4 '--att0': expected --rwm0 (exploration rwm)"),
    ('--nstates 1 --s0 0 --rwm0 0',
     "token 5 '0': expected exploration rwm, an integer in 1-100"),
    ('--nstates 1 --s0 0 --rwm0 4.5',
     "token 5 '4.5': expected exploration rwm, an integer in 1-100"),
    ('--nstates 1 --s0 1 --n0 1', "token 4 '--n0': expected end of string"),
    ('--nstates 2 --s0 1 --n0 0', "token 5 '0': expected number of transitions of state 0, an "
     "integer in 1-4"),
    ('--nstates 2 --s0 1 --n0 1 --n0x0 0 --c0x0 3 --p0x0 2 --w0x0 nan',
     "token 13 'nan': expected neighbour_count w, a real in [0, 20]"),
    ('--nstates 2 --s0 1 --n0 1 --n0x0 0 --c0x0 0',
     'token 10 (end of string): expected --p0x0 (black_floor p)'),
    ('--nstates x', "token 1 'x': expected number of states, an integer in 1-4"),
    ('--fsm-config --nroot 3', "token 1 '--nroot': expected --nstates (number of states)"),
    ('', 'token 0 (end of string): expected one of --fsm-config'),
    ('--foo 1', "token 0 '--foo': expected one of --fsm-config"),
    (BT_EXAMPLE[:-8], 'token 18 (end of string): expected --p01 (success probability of '
     'action 01)'),
    (BT_EXAMPLE[:-2], 'token 19 (end of string): expected success probability of action 01'),
    (BT_EXAMPLE.replace('--p01 0', '--p01 1.5'),
     "token 19 '1.5': expected success probability of action 01, a real in [0, 1]"),
    (BT_EXAMPLE.replace('--n00 6', '--n00 7'),
     "token 9 '7': expected type of node 00, an integer in 0-6"),
    (BT_EXAMPLE.replace('--nroot 3', '--nroot 5'),
     "token 1 '5': expected root node type (control-flow), an integer in 0-4"),
    (BT_EXAMPLE.replace('--nchild0 2', '--nchild0 10'),
     "token 7 '10': expected number of children of node 0, an integer in 1-9"),
    (BT_EXAMPLE.replace('--c00 5', '--c00 6'),
     "token 11 '6': expected condition code, an integer in 0-5"),
    (BT_EXAMPLE + ' --n1 0', "token 20 '--n1': expected end of string"),
    ('--nroot 4 --nchildroot 2', "token 3 '2': expected number of children of root, a "
     "negation, an integer in 1-1"),
    ('--rootnode 3', "token 1 '3': expected root node type, 0 (sequence*) in the 2018 format, "
     "an integer in 0-0"),
    ('--rootnode 0 --nchildsroot 1 --n0 0 --nc0 3',
     "token 7 '3': expected number of conditions of node 0, an integer in 1-2"),
    ('--nn-config --ninputs 24 --noutputs 2 --weights ' + '0 ' * 49,
     'token 55 (end of string): expected weight 49, a real in [-5, 5]'),
    ('--ninputs 24 --noutputs 2 --weights 6' + ' 0' * 49,
     "token 5 '6': expected weight 0, a real in [-5, 5]"),
    ('--ninputs 23', "token 1 '23': expected number of inputs, an integer in 24-24"),
])
def test_invalid_strings_name_the_token_and_what_was_expected(text, message):
    assert rejected(text).startswith(message)


def test_the_error_carries_index_token_and_expectation():
    with pytest.raises(AutomodeStringError) as raised:
        parse_state_machine('--nstates 1 --s0 9')
    error = raised.value
    assert (error.index, error.token, error.expected) == (3, '9', 'behaviour code, an integer '
                                                                  'in 0-5')


def test_a_leaf_root_or_more_than_nine_children_cannot_be_written():
    with pytest.raises(SoftwareError, match='^root: the AutoMoDe string needs a control-flow'):
        format_behaviour_tree(BehaviourTree(ActionNode(Behaviour.STOP)))
    wide = BehaviourTree(SequenceStar((ActionNode(Behaviour.STOP),) * 10))
    with pytest.raises(SoftwareError, match='^root: the AutoMoDe string allows at most 9'):
        format_behaviour_tree(wide)
    with pytest.raises(SoftwareError, match='expected control software'):
        format_software('--nstates 1')


def test_kind_specific_parsers_reject_the_other_kinds():
    with pytest.raises(AutomodeStringError, match="token 0 '--nroot': expected --nstates"):
        parse_state_machine(BT_EXAMPLE)
    assert isinstance(parse_software('--fsm-config ' + FSM_EXAMPLE), StateMachine)
