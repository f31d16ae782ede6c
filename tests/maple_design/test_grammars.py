"""The methods' irace grammars: generated from the catalogue, they parse and match facts d."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from maple_controller.modules.catalogue import BEHAVIOUR_ENTRIES, CONDITION_ENTRIES, ParameterType
from maple_design.methods.grammars import (
    GRAMMAR_NAMES,
    grammar_space,
    grammar_text,
    GrammarError,
)
from maple_design.race.expressions import Expression
from maple_design.race.parameter_file import format_parameters, parse_parameters
from maple_design.race.parameter_space import Categorical, Integer, is_fixed, Real

# d = the parameters that are not fixed, counted by hand from the grammars' descriptions:
# Maple: NumChildsRoot + 4 branches x (C, P, B, W, BI, WI + A, RWM, ATT, REP) = 1 + 4 x 10.
# ND: + per branch the negation choice and the negated condition's 6 = 1 + 4 x 17.
# FL: per branch 2 leaves x (type + 6 condition + 4 action) = 1 + 4 x 22.
# CA|CC: per branch 6 (left) + 1 + 6 + 4 (right) = 1 + 4 x 17. SP: Maple + 4 rho.
# Chocolate: all 133 (facts d.1). Dummies: rwm; rwm and the black floor's beta.
HAND_COUNTS = {
    'chocolate': (133, 133), 'maple': (62, 41), 'maple-icfn': (62, 41), 'maple-nd': (94, 69),
    'maple-fl': (106, 89), 'maple-cacc': (86, 69), 'maple-sp': (62, 45),
    'dummy-foraging': (3, 1), 'dummy-aggregation': (12, 2),
}


def reference_chocolate_grammar() -> str:
    """facts d.1 as test_parameter_file builds it by hand."""
    path = Path(__file__).with_name('test_parameter_file.py')
    spec = importlib.util.spec_from_file_location('reference_grammars', path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.chocolate_grammar()


def test_every_grammar_is_named_and_counted():
    assert set(GRAMMAR_NAMES) == set(HAND_COUNTS)


@pytest.mark.parametrize('name', GRAMMAR_NAMES)
def test_every_grammar_parses_and_reads_back_equal(name):
    text = grammar_text(name)
    space = parse_parameters(text, f'{name}.txt')
    assert space == grammar_space(name)
    assert parse_parameters(format_parameters(space)) == space
    assert text.startswith(f'# {name}: ')


@pytest.mark.parametrize('name', GRAMMAR_NAMES)
def test_the_number_of_parameters_and_d_match_the_hand_counts(name):
    space = grammar_space(name)
    assert (len(space.parameters), space.num_variables) == HAND_COUNTS[name]


@pytest.mark.parametrize('name', GRAMMAR_NAMES)
def test_every_switch_ends_with_a_space_and_every_domain_is_the_catalogues(name):
    domains = {(p.name, p.low, p.high, p.kind is ParameterType.INTEGER)
               for spec in (*BEHAVIOUR_ENTRIES, *CONDITION_ENTRIES) for p in spec.parameters}
    domains.add(('p', 0.0, 1.0, False))  # variant SP's rho
    for parameter in grammar_space(name).parameters:
        assert parameter.switch.endswith(' ') and ' ' not in parameter.switch.strip()
        module_parameter = parameter.switch.strip('- ').rstrip('0123456789x')
        if isinstance(parameter, (Integer, Real)) and module_parameter in ('rwm', 'att', 'rep',
                                                                             'p', 'w'):
            assert (module_parameter, parameter.lower, parameter.upper,
                    isinstance(parameter, Integer)) in domains, parameter


def test_chocolate_is_the_reference_grammar_with_the_catalogues_xi_domain():
    reference = reference_chocolate_grammar().replace('i (1, 10)', 'i (0, 10)')
    assert grammar_space('chocolate') == parse_parameters(reference)


def test_chocolate_targets_have_the_dependent_domain_0_to_num_states_minus_2():
    space = grammar_space('chocolate')
    target = space.parameter('N3x1')
    assert target.upper == Expression.parse('NumStates-2')
    assert space.bounds(target, {'NumStates': 4}) == (0.0, 2.0)
    assert target.condition == Expression.parse('NumConnections3 > 1')
    assert space.parameter('NumConnections0').condition == Expression.parse('NumStates > 1')


def test_maple_is_facts_d2_in_the_nroot_format():
    space = grammar_space('maple')
    fixed = {name: space.parameter(name) for name in ('RootNode', 'N2', 'NumChilds2', 'N20',
                                                      'N21', 'Rho21')}
    assert {name: (p.switch, p.values) for name, p in fixed.items()} == {
        'RootNode': ('--nroot ', ('3',)), 'N2': ('--n2 ', ('0',)),
        'NumChilds2': ('--nchild2 ', ('2',)), 'N20': ('--n20 ', ('6',)),
        'N21': ('--n21 ', ('5',)), 'Rho21': ('--p21 ', ('0',))}
    assert space.parameter('NumChildsRoot') == Integer('NumChildsRoot', '--nchildroot ', 1, 4)
    assert space.parameter('N3').condition == Expression.parse('NumChildsRoot > 3')
    assert space.parameter('P20').condition == Expression.parse('C20 %in% c(0, 1, 2, 5)')
    assert space.parameter('RWM21').condition == Expression.parse('A21 == 0')


@pytest.mark.parametrize('name, node_types', [
    ('maple-icfn', {'RootNode': ('1',), 'N0': ('2',), 'N00': ('6',), 'N01': ('5',)}),
    ('maple-nd', {'RootNode': ('3',), 'N0': ('0',), 'N00': ('4', '6'), 'NumChilds00': ('1',),
                  'N000': ('6',), 'N01': ('5',)}),
    ('maple-fl', {'RootNode': ('3',), 'N0': ('0',), 'N00': ('5', '6'), 'N01': ('5', '6')}),
    ('maple-cacc', {'RootNode': ('3',), 'N0': ('0',), 'N00': ('6',), 'N01': ('5', '6')}),
    ('maple-sp', {'RootNode': ('3',), 'N0': ('0',), 'N00': ('6',), 'N01': ('5',)}),
])
def test_each_variant_allows_the_node_types_the_paper_describes(name, node_types):
    space = grammar_space(name)
    assert {n: space.parameter(n).values for n in node_types} == node_types


def test_only_variant_sp_tunes_the_action_success_probability():
    for name in ('maple', 'maple-icfn', 'maple-nd', 'maple-cacc'):
        assert all(is_fixed(p) for p in grammar_space(name).parameters
                   if p.name.startswith('Rho'))
    rho = grammar_space('maple-sp').parameter('Rho31')
    assert rho == Real('Rho31', '--p31 ', 0.0, 1.0, condition=Expression.parse('N31 == 5'))


def test_the_dummies_fix_everything_but_the_module_parameters():
    foraging = grammar_space('dummy-foraging')
    assert [p.name for p in foraging.parameters if not is_fixed(p)] == ['RWM0']
    aggregation = grammar_space('dummy-aggregation')
    assert [p.name for p in aggregation.parameters if not is_fixed(p)] == ['RWM0', 'P0x0']
    never = aggregation.parameter('P1x0')
    assert isinstance(never, Categorical) and never.values == ('0',)


def test_an_unknown_grammar_names_the_known_ones():
    with pytest.raises(GrammarError, match='unknown grammar .maple-xx.*known: chocolate, maple'):
        grammar_text('maple-xx')
