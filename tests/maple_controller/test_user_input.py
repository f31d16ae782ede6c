"""Users' files are read within bounds, and every bad one is a one-line `InputError`."""

from __future__ import annotations

import time

from hypothesis import given, settings
from hypothesis import strategies as st
import pytest
import yaml

from maple_controller.modules.catalogue import Behaviour
from maple_controller.software.automode_string import format_software, parse_software
from maple_controller.software.behaviour_tree import (
    ActionNode,
    BehaviourTree,
    MAX_TREE_DEPTH,
    Negation,
    Sequence,
)
from maple_controller.software.btcpp_xml import from_btcpp_xml, to_btcpp_xml
from maple_controller.software.parameters import SoftwareError
from maple_controller.software.source import load_software
from maple_controller.user_input import (
    excerpt,
    InputError,
    load_json,
    load_yaml,
    MAX_NESTING_DEPTH,
    MAX_YAML_NODES,
    read_text_file,
)


def alias_bomb(levels: int, copies: int) -> str:
    lines = ['a0: &a0 [x]']
    for level in range(1, levels + 1):
        lines.append(f'a{level}: &a{level} [' + ', '.join([f'*a{level - 1}'] * copies) + ']')
    return '\n'.join(lines) + f'\ntype: *a{levels}\n'


def deep_tree(depth: int) -> BehaviourTree:
    node = ActionNode(Behaviour.STOP, (), 0.0)
    for _ in range(depth):
        node = Negation(node)
    return BehaviourTree(Sequence((node,)))


def test_a_file_over_the_bound_is_refused_naming_the_bound(tmp_path):
    path = tmp_path / 'big.txt'
    path.write_text('x' * 101)
    with pytest.raises(InputError, match=r'big\.txt: 101 bytes, more than the 100 bytes'):
        read_text_file(path, max_bytes=100)
    assert read_text_file(path, max_bytes=101) == 'x' * 101


def test_devices_and_directories_are_not_read(tmp_path):
    for path in ('/dev/zero', '/dev/urandom', tmp_path):
        with pytest.raises(InputError, match='not a regular file'):
            read_text_file(path)
    with pytest.raises(InputError, match='cannot read the file'):
        read_text_file(tmp_path / 'missing.yaml')


@pytest.mark.parametrize('data, problem', [
    ('état'.encode('utf-16'), 'the text is UTF-16; save it as UTF-8'),
    ('état'.encode('utf-32'), 'the text is UTF-32'),
    ('état'.encode('latin-1'), r'not UTF-8 text \(byte 0 is 0xe9\)'),
    (b'--nstates 1\x00', 'holds NUL bytes'),
])
def test_text_other_than_utf8_is_named(tmp_path, data, problem):
    path = tmp_path / 'software.txt'
    path.write_bytes(data)
    with pytest.raises(InputError, match=problem):
        read_text_file(path)


def test_a_utf8_byte_order_mark_is_dropped(tmp_path):
    path = tmp_path / 'software.txt'
    path.write_bytes('\ufeffétat'.encode())
    assert read_text_file(path) == 'état'


def test_an_alias_bomb_is_refused_before_it_is_built():
    started = time.process_time()
    with pytest.raises(InputError, match=f'more than {MAX_YAML_NODES} YAML nodes'):
        load_yaml(alias_bomb(9, 9), 'bomb.yaml')
    assert time.process_time() - started < 5.0
    assert load_yaml(alias_bomb(2, 3), 'small.yaml')['type'] == [[['x']] * 3] * 3


@pytest.mark.parametrize('text', ['x: ' + '[' * 800 + ']' * 800,
                                  ''.join('  ' * i + 'a:\n' for i in range(400))])
def test_deep_nesting_is_refused_naming_the_line(text):
    with pytest.raises(InputError, match=f'deep.yaml: line [0-9]+: nested deeper than '
                                         f'{MAX_NESTING_DEPTH} levels'):
        load_yaml(text, 'deep.yaml')


@pytest.mark.parametrize('text, problem', [
    ('? [a, b]\n: 1\n', 'line 1, column 3: found unhashable key'),
    ('a: [1, 2\n', r'line 2, column 1: expected .*'),
    ('a: *nowhere\n', "line 1, column 4: found undefined alias 'nowhere'"),
])
def test_yaml_mistakes_name_the_line(text, problem):
    with pytest.raises(InputError, match=f'^x.yaml: {problem}'):
        load_yaml(text, 'x.yaml')


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=200))
def test_any_text_loads_or_gives_an_input_error(text):
    try:
        load_yaml(text, 'fuzz.yaml')
    except InputError as error:
        assert '\n' not in str(error)


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet=st.sampled_from(list('[]{}&*ab: ,-\n?!')), max_size=300))
def test_yaml_shaped_text_loads_or_gives_an_input_error(text):
    try:
        load_yaml(text, 'fuzz.yaml')
    except InputError:
        pass


def test_excerpts_are_short():
    assert excerpt('abc') == "'abc'"
    long = excerpt('9' * 5000)
    assert len(long) < 80 and '5002 characters' in long


@pytest.mark.parametrize('name, content, problem', [
    ('bigint.txt', '--bt-config --nroot 0 --nchildroot 1 --n0 ' + '9' * 5000,
     r"token 6 '9{39}\.\.\. \(5002 characters\): expected type of node 0"),
    ('bomb.yaml', alias_bomb(9, 9), 'YAML nodes once its aliases are expanded'),
    ('deep.yaml', 'x: ' + '[' * 800 + ']' * 800, 'nested deeper than'),
    ('hash.yaml', '? [a, b]\n: 1\n', 'found unhashable key'),
    ('huge.yaml', 'type: state_machine\nstates:\n- behaviour: exploration\n'
                  f'  parameters: {{rwm: {"9" * 400}}}\n  transitions: []\n',
     'expected an integer'),
    ('deep.txt', format_software(deep_tree(200)), f'at most {MAX_TREE_DEPTH} levels deep'),
    ('deep.xml', to_btcpp_xml(deep_tree(200)), f'at most {MAX_TREE_DEPTH} levels deep'),
])
def test_hostile_software_files_give_one_line_errors(tmp_path, name, content, problem):
    path = tmp_path / name
    path.write_text(content)
    started = time.process_time()
    with pytest.raises(SoftwareError, match=problem) as raised:
        load_software(str(path))
    assert time.process_time() - started < 5.0
    message = str(raised.value)
    assert message.startswith(str(path)) and '\n' not in message and len(message) < 400


def test_trees_at_the_depth_bound_still_read():
    tree = deep_tree(MAX_TREE_DEPTH - 2)
    assert parse_software(format_software(tree)) == tree
    assert from_btcpp_xml(to_btcpp_xml(tree)) == tree


def test_xml_software_files_are_read(tmp_path):
    tree = deep_tree(2)
    path = tmp_path / 'tree.xml'
    path.write_text(to_btcpp_xml(tree))
    assert load_software(str(path)) == tree


def test_yaml_documents_are_what_safe_load_gives():
    text = 'a: &x [1, 2.5, {b: null}]\nc: *x\n'
    assert load_yaml(text, 'x.yaml') == yaml.safe_load(text)


def test_json_nested_too_deep_is_refused_before_it_is_parsed_issue_24():
    with pytest.raises(InputError, match='run.json: nested deeper than 64 levels'):
        load_json('[' * 100_000, 'run.json')


@pytest.mark.parametrize('text, message', [
    ('{"a": 1', r'run.json: line 1, column 8: not valid JSON'),
    ('{"a": ' + '9' * 5000 + '}', r'run.json: not valid JSON \(.*4300 digits'),
])
def test_bad_json_is_one_input_error_naming_the_file(text, message):
    with pytest.raises(InputError, match=message):
        load_json(text, 'run.json')


def test_brackets_inside_json_strings_do_not_count_as_nesting():
    text = r'{"a": "[[[[\"{{{{"}'
    assert load_json(text, 'run.json', max_depth=1) == {'a': '[[[["{{{{'}
