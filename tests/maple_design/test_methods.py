"""The method registry: every sampled configuration is valid software of the right architecture."""

from __future__ import annotations

import pytest

from maple_controller.modules.catalogue import Behaviour, Condition
from maple_controller.software.automode_string import format_software, parse_software
from maple_controller.software.behaviour_tree import (
    ActionNode,
    BehaviourTree,
    ConditionNode,
    Negation,
    SelectorStar,
    Sequence,
    TreeArchitecture,
    validate,
)
from maple_controller.software.state_machine import StateMachine
from maple_design.episodes.missions import cached_mission
from maple_design.methods.methods import (
    command_line,
    configuration_from_command_line,
    DesignMethod,
    method_by_name,
    MethodError,
    METHODS,
    Optimiser,
    SoftwareKind,
)
from maple_design.race.parameter_space import ConfigurationError
from maple_design.race.sampling import sample_uniform

# facts c.3
FSM_EXAMPLE = ('--nstates 2 --s0 0 --rwm0 4 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.57 --s1 2 --n1 1 '
               '--n1x0 0 --c1x0 2 --p1x0 0.57')
BT_EXAMPLE = ('--nroot 3 --nchildroot 1 --n0 0 --nchild0 2 --n00 6 --c00 5 --p00 0.26 --n01 5 '
              '--a01 1 --p01 0')
TREE_METHODS = {'maple': TreeArchitecture.MAPLE, 'maple-icfn': TreeArchitecture.ICFN,
                'maple-nd': TreeArchitecture.ND, 'maple-fl': TreeArchitecture.FL,
                'maple-cacc': TreeArchitecture.CA_CC, 'maple-sp': TreeArchitecture.SP}
SAMPLES = 300


def grammar_methods() -> list[DesignMethod]:
    resolved = [method_by_name('dummy', objective) for objective in ('foraging', 'aggregation')]
    return [m for m in METHODS.values() if m.space is not None] + resolved


def sampled_software(method: DesignMethod, seed: int = 11):
    candidates = sample_uniform(method.space, SAMPLES, 1, seed)
    return [(c.configuration, method.software_from_configuration(c.configuration))
            for c in candidates]


def test_the_registry_holds_every_method_of_the_paper():
    assert tuple(METHODS) == ('maple', 'maple-icfn', 'maple-nd', 'maple-fl', 'maple-cacc',
                              'maple-sp', 'chocolate', 'dummy', 'evostick')
    assert all(name == method.name for name, method in METHODS.items())
    assert {name: METHODS[name].tree_architecture for name in TREE_METHODS} == TREE_METHODS
    assert METHODS['chocolate'].kind is SoftwareKind.STATE_MACHINE
    assert METHODS['evostick'].kind is SoftwareKind.NEURAL_NETWORK
    assert METHODS['evostick'].optimiser is Optimiser.EVOLUTION
    assert METHODS['evostick'].space is None


@pytest.mark.parametrize('method', grammar_methods(), ids=lambda m: m.name)
def test_hundreds_of_uniform_configurations_are_valid_software_that_round_trips(method):
    for configuration, software in sampled_software(method):
        assert isinstance(software, method.kind.value)
        if method.tree_architecture is not None:
            validate(software, method.tree_architecture)
        text = format_software(software, with_switch=False)
        assert text == command_line(method.space, configuration)
        assert parse_software(text) == software
        assert configuration_from_command_line(method.space, text) == configuration


@pytest.mark.parametrize('name, feature', [
    ('maple-icfn', lambda t: isinstance(t.root, SelectorStar)
     and all(isinstance(b, Sequence) for b in t.root.children)),
    ('maple-nd', lambda t: any(isinstance(b.children[0], Negation) for b in t.root.children)),
    ('maple-fl', lambda t: any(isinstance(b.children[0], ActionNode) for b in t.root.children)),
    ('maple-fl', lambda t: any(isinstance(b.children[1], ConditionNode)
                               for b in t.root.children)),
    ('maple-cacc', lambda t: any(isinstance(b.children[1], ConditionNode)
                                 for b in t.root.children)),
    ('maple-sp', lambda t: any(b.children[1].success_probability > 0 for b in t.root.children)),
])
def test_sampling_reaches_what_sets_each_variant_apart(name, feature):
    assert any(feature(tree) for _, tree in sampled_software(METHODS[name]))


def test_sampling_reaches_every_number_of_branches_and_states():
    assert {len(t.root.children) for _, t in sampled_software(METHODS['maple'])} == {1, 2, 3, 4}
    assert {len(m.states) for _, m in sampled_software(METHODS['chocolate'])} == {1, 2, 3, 4}


def test_the_chocolate_example_of_facts_c3_is_a_point_of_the_chocolate_space():
    method = METHODS['chocolate']
    configuration = method.space.configuration({
        'NumStates': 2, 'S0': '0', 'RWM0': 4, 'NumConnections0': 1, 'N0x0': 0, 'C0x0': '0',
        'P0x0': 0.57, 'S1': '2', 'NumConnections1': 1, 'N1x0': 0, 'C1x0': '2', 'P1x0': 0.57})
    software = method.software_from_configuration(configuration)
    assert format_software(software, with_switch=False) == FSM_EXAMPLE
    assert configuration_from_command_line(method.space, f'--fsm-config {FSM_EXAMPLE}') == (
        configuration)


def test_the_maple_example_of_facts_c3_is_a_point_of_the_maple_space():
    method = METHODS['maple']
    configuration = method.space.configuration({
        'RootNode': '3', 'NumChildsRoot': 1, 'N0': '0', 'NumChilds0': '2', 'N00': '6',
        'C00': '5', 'P00': 0.26, 'N01': '5', 'A01': '1', 'Rho01': '0'})
    software = method.software_from_configuration(configuration)
    assert format_software(software, with_switch=False) == BT_EXAMPLE
    assert configuration_from_command_line(method.space, BT_EXAMPLE) == configuration


def test_the_maple_example_is_a_point_of_every_variant_that_contains_maple():
    with pytest.raises(MethodError, match="token 1 '3': parameter RootNode takes one of 1"):
        configuration_from_command_line(METHODS['maple-icfn'].space, BT_EXAMPLE)
    for name in ('maple-nd', 'maple-fl', 'maple-cacc', 'maple-sp'):
        configuration = configuration_from_command_line(METHODS[name].space, BT_EXAMPLE)
        software = METHODS[name].software_from_configuration(configuration)
        assert format_software(software, with_switch=False) == BT_EXAMPLE


def test_the_dummy_follows_the_missions_objective():
    for mission, dummy in (('foraging', 'dummy-foraging'), ('aggregation', 'dummy-aggregation')):
        objective = cached_mission(mission).objective.name
        assert method_by_name('dummy', objective).name == dummy
    with pytest.raises(MethodError, match="objective 'spread'.*known: foraging, aggregation"):
        method_by_name('dummy', 'spread')
    assert method_by_name('maple', 'spread') is METHODS['maple']


def test_the_foraging_dummy_explores_and_the_aggregation_dummy_stops_on_black_for_good():
    foraging = method_by_name('dummy', 'foraging')
    for _, machine in sampled_software(foraging)[:20]:
        assert [s.behaviour for s in machine.states] == [Behaviour.EXPLORATION]
    aggregation = method_by_name('dummy', 'aggregation')
    for _, machine in sampled_software(aggregation)[:20]:
        explore, stop = machine.states
        assert (explore.behaviour, stop.behaviour) == (Behaviour.EXPLORATION, Behaviour.STOP)
        assert [(t.condition, t.target) for t in explore.transitions] == [
            (Condition.BLACK_FLOOR, 1)]
        assert [(t.condition, t.parameters) for t in stop.transitions] == [
            (Condition.FIXED_PROBABILITY, (('p', 0.0),))]


def test_an_unknown_method_names_the_known_ones():
    with pytest.raises(MethodError, match="unknown method 'vanilla'.*known: maple, maple-icfn"):
        method_by_name('vanilla')


def test_methods_without_a_space_say_how_they_are_designed():
    configuration = sample_uniform(METHODS['maple'].space, 1, 1, 1)[0].configuration
    with pytest.raises(MethodError, match='for_objective'):
        METHODS['dummy'].software_from_configuration(configuration)
    with pytest.raises(MethodError, match='evostick.evolve'):
        METHODS['evostick'].software_from_configuration(configuration)


def test_a_configuration_of_another_space_is_rejected():
    configuration = sample_uniform(METHODS['maple'].space, 1, 1, 1)[0].configuration
    with pytest.raises(ConfigurationError):
        METHODS['chocolate'].software_from_configuration(configuration)


@pytest.mark.parametrize('text, words', [
    (BT_EXAMPLE.replace('--nchildroot', '--nchildren'), 'token 2: expected --nchildroot'),
    (BT_EXAMPLE + ' --n1 0', "token 20 '--n1': no active parameter left"),
    (BT_EXAMPLE.replace('--c00 5', '--c00 7'), "token 11 '7'"),
    (BT_EXAMPLE.replace('--p00 0.26', '--p00 x'), 'is a real'),
])
def test_a_foreign_command_line_is_rejected_naming_the_token(text, words):
    with pytest.raises(MethodError, match=words):
        configuration_from_command_line(METHODS['maple'].space, text)


def test_the_tree_of_a_configuration_is_the_tree_the_string_says():
    configuration = configuration_from_command_line(METHODS['maple'].space, BT_EXAMPLE)
    tree = METHODS['maple'].software_from_configuration(configuration)
    assert isinstance(tree, BehaviourTree)
    assert tree.root.children[0].children == (
        ConditionNode(Condition.FIXED_PROBABILITY, {'p': 0.26}), ActionNode(Behaviour.STOP))
    assert isinstance(METHODS['chocolate'].software_from_configuration(
        configuration_from_command_line(METHODS['chocolate'].space, FSM_EXAMPLE)), StateMachine)
