"""irace parameter files: the reference grammars load, errors have positions, writes round-trip."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
import pytest

from maple_design.race.expressions import Expression
from maple_design.race.parameter_file import (
    format_parameters,
    MAX_FORBIDDEN_RULES,
    MAX_PARAMETERS,
    ParameterFileError,
    parse_parameters,
)
from maple_design.race.parameter_space import Categorical, Integer, Ordinal, ParameterSpace, Real


def chocolate_grammar() -> str:
    """The Chocolate FSM grammar of automode-facts d.1 (grammar_generator.sh 4 4), 133 lines."""
    lines = ['NumStates "--nstates " i (1, 4)']
    for i in range(4):
        lines += [f'S{i} "--s{i} " c (0, 1, 2, 3, 4, 5) | NumStates > {i}',
                  f'RWM{i} "--rwm{i} " i (1, 100) | S{i} == 0',
                  f'ATT{i} "--att{i} " r (1, 5) | S{i} == 4',
                  f'REP{i} "--rep{i} " r (1, 5) | S{i} == 5',
                  f'NumConnections{i} "--n{i} " i (1, 4) | NumStates > {max(i, 1)}']
        for j in range(4):
            c = f'C{i}x{j}'
            lines += [f'N{i}x{j} "--n{i}x{j} " i (0, "NumStates-2") | NumConnections{i} > {j}',
                      f'{c} "--c{i}x{j} " c (0, 1, 2, 3, 4, 5) | NumConnections{i} > {j}',
                      f'P{i}x{j} "--p{i}x{j} " r (0, 1) | {c} %in% c(0, 1, 2, 5)',
                      f'B{i}x{j} "--p{i}x{j} " i (1, 10) | {c} == 3',
                      f'W{i}x{j} "--w{i}x{j} " r (0, 20) | {c} == 3',
                      f'BI{i}x{j} "--p{i}x{j} " i (1, 10) | {c} == 4',
                      f'WI{i}x{j} "--w{i}x{j} " r (0, 20) | {c} == 4']
    return '# Chocolate\n' + '\n'.join(lines) + '\n'


def maple_grammar() -> str:
    """The Maple BT grammar of automode-facts d.2 (grammar_bt_generator.sh 4 2, old format)."""
    lines = ['RootNode "--rootnode " c (0)', 'NumChildsRoot "--nchildsroot " i (1, 4)']
    for i in range(4):
        lines += [f'N{i} "--n{i} " c (0) | NumChildsRoot > {i}',
                  f'NumConds{i} "--nc{i} " i (1, 2) | N{i} == 0']
        for k in range(2):
            c = f'C{i}x{k}'
            lines += [f'{c} "--c{i}x{k} " c (0, 1, 2, 3, 4, 5) | NumConds{i} > {k}',
                      f'P{i}x{k} "--p{i}x{k} " r (0, 1) | {c} %in% c(0, 1, 2, 5)',
                      f'B{i}x{k} "--p{i}x{k} " i (1, 10) | {c} == 3',
                      f'W{i}x{k} "--w{i}x{k} " r (0, 20) | {c} == 3',
                      f'BI{i}x{k} "--p{i}x{k} " i (1, 10) | {c} == 4',
                      f'WI{i}x{k} "--w{i}x{k} " r (0, 20) | {c} == 4']
        lines += [f'Action{i} "--a{i} " c (0, 1, 2, 3, 4, 5) | N{i} == 0',
                  f'RWM{i} "--rwm{i} " i (1, 100) | Action{i} == 0',
                  f'ATT{i} "--att{i} " r (1, 5) | Action{i} == 4',
                  f'REP{i} "--rep{i} " r (1, 5) | Action{i} == 5']
    return '\n'.join(lines) + '\n'


def test_the_chocolate_grammar_loads_with_its_dependent_transition_targets():
    space = parse_parameters(chocolate_grammar(), 'new_grammar.txt')
    assert len(space.parameters) == 133
    assert space.num_variables == 133
    target = space.parameter('N1x2')
    assert target.lower == 0 and target.upper == Expression.parse('NumStates-2')
    assert space.parameter('B0x0').switch == space.parameter('P0x0').switch == '--p0x0 '
    assert space.bounds(target, {'NumStates': 4}) == (0.0, 2.0)


def test_the_maple_grammar_loads_and_its_fixed_nodes_do_not_count_in_d():
    space = parse_parameters(maple_grammar(), 'test_grammar_bt.txt')
    assert len(space.parameters) == 2 + 4 * (2 + 2 * 6 + 4)
    assert space.num_variables == len(space.parameters) - 5  # RootNode and N0..N3 are fixed


def test_the_facts_acotsp_example_loads():
    text = """algorithm    "--"             c     (as,mmas,eas,ras,acs)
alpha        "--alpha "       r     (0.00, 5.00)
ants         "--ants "        i,log (5, 100)
q0           "--q0 "          r     (0.0, 1.0)           | algorithm == "acs"
elitistants  "--elitistants " i     (1, ants)            | algorithm == "eas"
"""
    space = parse_parameters(text)
    assert space.parameter('ants').log
    assert space.parameter('elitistants').upper == Expression.parse('ants')
    assert space.parameter('algorithm').values == ('as', 'mmas', 'eas', 'ras', 'acs')


@pytest.mark.parametrize('text, line, column, words', [
    ('a "--a " c (x, y)\nb "--b " q (1, 2)\n', 2, 10, 'unknown type'),
    ('a "--a " i (1, 2.5)\n', 1, 16, 'not an integer'),
    ('a "--a " r (0, 1) | a >\n', 1, 24, 'unexpected'),
    ('a "--a " r (0, 1)\nb --b r (0, 1)\n', 2, 3, 'quoted switch'),
    ('a "--a " r (0, 1\n', 1, 12, 'unclosed'),
    ('a "--a " r (0, 1, 2)\n', 1, 12, 'two bounds'),
    ('a "--a " r (0, 1) b\n', 1, 19, 'condition'),
    ('a "--a " c (x, , y)\n', 1, 16, 'empty value'),
    ('a "--a " r (1, 0)\n', 1, 1, 'lower bound'),
    ('a "--a " r (0, 1) | zz == 1\n', 1, 1, 'unknown parameters'),
    ('a "--a " r (0, 1)\n[forbidden]\na > (1\n', 3, 7, 'expected'),
    ('a "--a " c,log (x)\n', 1, 10, 'log scale'),
])
def test_a_malformed_file_is_reported_with_file_line_and_column(text, line, column, words):
    with pytest.raises(ParameterFileError) as raised:
        parse_parameters(text, 'grammar.txt')
    error = raised.value
    assert (error.source, error.line, error.column) == ('grammar.txt', line, column), str(error)
    assert words in str(error)
    assert str(error).startswith(f'grammar.txt:{line}:{column}: ')


def test_forbidden_and_global_sections_are_read_and_written():
    text = 'a "-a " i (1, 5)\nb "-b " c (x, y)\n\n[forbidden]\na > 3 & b == "x"\n'
    space = parse_parameters(text + '[global]\ndigits = 3\n')
    assert space.digits == 3 and [r.text for r in space.forbidden] == ['a > 3 & b == "x"']
    assert parse_parameters(format_parameters(space, with_digits=True)) == space


def test_comments_are_ignored_outside_quotes():
    space = parse_parameters('a "--a#1 " c (x, "y#z")  # a comment\n')
    assert space.parameter('a').switch == '--a#1 '
    assert space.parameter('a').values == ('x', 'y#z')


def test_the_reference_grammars_round_trip():
    for text in (chocolate_grammar(), maple_grammar()):
        space = parse_parameters(text)
        assert parse_parameters(format_parameters(space)) == space


names = st.from_regex(r'[A-Za-z][A-Za-z0-9_]{0,6}', fullmatch=True).filter(
    lambda n: n not in ('TRUE', 'FALSE', 'NA', 'T', 'F'))
switches = st.text(st.characters(blacklist_characters='"\n\r', blacklist_categories=('Cs',)),
                   max_size=8)
levels = st.lists(st.text(st.characters(blacklist_characters='"\n\r\'',
                                        blacklist_categories=('Cs', 'Z', 'C')),
                          min_size=1, max_size=5), min_size=1, max_size=4, unique=True)
numbers = st.floats(-1e6, 1e6, allow_nan=False).map(lambda x: round(x, 3))


@st.composite
def parameter_spaces(draw):
    chosen = draw(st.lists(names, min_size=1, max_size=6, unique=True))
    parameters = []
    for index, name in enumerate(chosen):
        kind = draw(st.sampled_from(('c', 'o', 'i', 'r')))
        condition = None
        if index and draw(st.booleans()):
            condition = Expression.parse(f'{chosen[index - 1]} != "zz" | {name[:0]}TRUE')
        switch = draw(switches)
        if kind in ('c', 'o'):
            cls = Categorical if kind == 'c' else Ordinal
            parameters.append(cls(name, switch, tuple(draw(levels)), condition))
            continue
        lower = draw(numbers)
        upper = lower + draw(st.floats(0.5, 1e4).map(lambda x: round(x, 2)))
        log = draw(st.booleans()) and lower > 0
        if kind == 'i':
            parameters.append(Integer(name, switch, int(lower), int(lower) + int(upper - lower)
                                      + 1, log and int(lower) > 0, condition))
        else:
            parameters.append(Real(name, switch, lower, upper, log, condition))
    return ParameterSpace(tuple(parameters), digits=draw(st.integers(0, 6)))


@settings(max_examples=60, deadline=None)
@given(space=parameter_spaces())
def test_any_space_written_reads_back_equal(space):
    assert parse_parameters(format_parameters(space, with_digits=True)) == space


@pytest.mark.parametrize('bound, words', [
    ('(' * 20_000 + '2' + ')' * 20_000, 'more than 256 tokens'),
    ('(' * 40 + '2' + ')' * 40, 'nested deeper than 32 levels'),
    ('-' * 40 + '2', 'nested deeper than 32 levels'),
    ('9' * 50, 'more than 40 characters'),
])
def test_a_hostile_expression_is_refused_before_it_can_exhaust_the_stack_issue_24(bound, words):
    with pytest.raises(ParameterFileError, match=words):
        parse_parameters(f'a "--a " i (1, "{bound}")\n', 'deep.txt')


def test_a_file_of_too_many_parameters_or_rules_is_refused_at_the_first_one_too_many_issue_24():
    many = ''.join(f'p{i} "--p{i} " i (1, 10)\n' for i in range(MAX_PARAMETERS + 1))
    with pytest.raises(ParameterFileError, match=f'many.txt:{MAX_PARAMETERS + 1}:1: more than'):
        parse_parameters(many, 'many.txt')
    rules = 'p "--p " i (1, 10)\n[forbidden]\n' + 'p > 100\n' * (MAX_FORBIDDEN_RULES + 1)
    with pytest.raises(ParameterFileError, match=f'more than {MAX_FORBIDDEN_RULES} forbidden'):
        parse_parameters(rules, 'rules.txt')
