from __future__ import annotations

import re

from hypothesis import given, settings
from hypothesis import strategies as st

from maple_controller.software.automode_string import parse_software
from maple_controller.software.behaviour_tree import child_paths
from maple_controller.software.dot import state_machine_to_dot, tree_to_dot
from support.software import any_maple_trees, general_trees, state_machines

NODE = re.compile(r'^  (\w+) \[label="((?:[^"\\]|\\.)*)", shape=(\w+)(, style=rounded)?\];$')
EDGE = re.compile(r'^  (\w+) -> (\w+)(?: \[label="((?:[^"\\]|\\.)*)"\])?;$')


def parse(text):
    """Split DOT text into (name, nodes {id: (label, shape)}, edges [(from, to, label)])."""
    lines = text.splitlines()
    header = re.fullmatch(r'digraph (\w+) \{', lines[0])
    assert header and lines[-1] == '}' and lines[1] == '  node [fontname="Helvetica"];'
    nodes, edges = {}, []
    for line in lines[2:-1]:
        node, edge = NODE.match(line), EDGE.match(line)
        assert node or edge, line
        if node:
            assert node.group(1) not in nodes
            nodes[node.group(1)] = (node.group(2), node.group(3))
        else:
            edges.append(edge.groups())
    return header.group(1), nodes, edges


def count_nodes(node, path='root'):
    return 1 + sum(count_nodes(child, p) for p, child in child_paths(node, path))


def test_a_maple_tree_is_drawn_with_the_papers_symbols():
    tree = parse_software('--nroot 3 --nchildroot 1 --n0 0 --nchild0 2 --n00 6 --c00 5 '
                          '--p00 0.26 --n01 5 --a01 0 --rwm01 5 --p01 0')
    name, nodes, edges = parse(tree_to_dot(tree))
    assert name == 'behaviour_tree'
    assert nodes == {'n0': ('->*', 'box'), 'n1': ('?', 'box'),
                     'n2': (r'fixed_probability\np=0.26', 'ellipse'),
                     'n3': (r'exploration\nrwm=5', 'box')}
    assert edges == [('n0', 'n1', None), ('n1', 'n2', None), ('n1', 'n3', None)]


@settings(max_examples=40, deadline=None)
@given(st.one_of(any_maple_trees(), general_trees()))
def test_every_tree_gives_a_digraph_with_one_node_per_tree_node_and_a_tree_of_edges(tree):
    _, nodes, edges = parse(tree_to_dot(tree, name='t'))
    assert len(nodes) == count_nodes(tree.root)
    assert len(edges) == len(nodes) - 1
    targets = [target for _, target, _ in edges]
    assert sorted(targets) == sorted(set(nodes) - {'n0'})
    assert all(source in nodes for source, _, _ in edges)


def test_a_state_machine_is_drawn_with_labelled_transitions():
    machine = parse_software('--nstates 2 --s0 0 --rwm0 4 --n0 1 --n0x0 0 --c0x0 0 '
                             '--p0x0 0.57 --s1 2 --n1 1 --n1x0 0 --c1x0 2 --p1x0 0.57')
    name, nodes, edges = parse(state_machine_to_dot(machine))
    assert name == 'state_machine'
    assert nodes == {'s0': (r'0: exploration\nrwm=4', 'doublecircle'),
                     's1': ('1: phototaxis', 'circle')}
    assert edges == [('s0', 's1', r'black_floor\np=0.57'), ('s1', 's0', r'white_floor\np=0.57')]


@settings(max_examples=40, deadline=None)
@given(state_machines())
def test_every_state_machine_gives_one_edge_per_transition(machine):
    _, nodes, edges = parse(state_machine_to_dot(machine))
    assert list(nodes) == [f's{i}' for i in range(len(machine.states))]
    expected = [(f's{i}', f's{t.target}') for i, s in enumerate(machine.states)
                for t in s.transitions]
    assert [(a, b) for a, b, _ in edges] == expected
