from __future__ import annotations

import xml.etree.ElementTree as ElementTree

from hypothesis import given, settings
from hypothesis import strategies as st
import pytest

from maple_controller.modules.catalogue import Behaviour, BEHAVIOUR_ENTRIES, CONDITION_ENTRIES
from maple_controller.software.automode_string import parse_behaviour_tree
from maple_controller.software.behaviour_tree import (
    ActionNode,
    BehaviourTree,
    Negation,
    Selector,
    SelectorStar,
    Sequence,
    SequenceStar,
)
from maple_controller.software.btcpp_xml import (
    from_btcpp_xml,
    module_id,
    to_btcpp_xml,
    XmlFormatError,
)
from support.software import any_maple_trees, general_trees

TREE = parse_behaviour_tree(
    '--nroot 3 --nchildroot 1 --n0 0 --nchild0 2 --n00 6 --c00 3 --p00 4 --w00 2.5 --n01 5 '
    '--a01 3 --p01 0')


def test_the_document_is_btcpp_v4_with_the_tree_and_the_groot_model():
    document = ElementTree.fromstring(to_btcpp_xml(TREE, tree_id='Aggregation'))
    assert (document.tag, document.attrib) == (
        'root', {'BTCPP_format': '4', 'main_tree_to_execute': 'Aggregation'})
    main, model = list(document)
    assert (main.tag, main.get('ID'), model.tag) == ('BehaviorTree', 'Aggregation',
                                                      'TreeNodesModel')
    (root,) = list(main)
    assert root.tag == 'Sequence'
    (branch,) = list(root)
    assert branch.tag == 'ReactiveFallback'
    condition, action = list(branch)
    assert (condition.tag, condition.attrib) == ('NeighbourCount', {'p': '4', 'w': '2.5'})
    assert (action.tag, action.attrib) == ('AntiPhototaxis', {'success_probability': '0'})


@pytest.mark.parametrize('node, tag', [
    (Selector, 'ReactiveFallback'), (SelectorStar, 'Fallback'),
    (Sequence, 'ReactiveSequence'), (SequenceStar, 'Sequence'), (Negation, 'Inverter'),
])
def test_control_nodes_map_to_the_btcpp_node_with_the_same_memory(node, tag):
    child = ActionNode(Behaviour.STOP)
    tree = BehaviourTree(Sequence((node(child) if node is Negation else node((child,)),)))
    document = ElementTree.fromstring(to_btcpp_xml(tree))
    assert document.find('BehaviorTree/ReactiveSequence')[0].tag == tag


def test_the_model_declares_all_twelve_modules_with_their_ports():
    model = ElementTree.fromstring(to_btcpp_xml(TREE)).find('TreeNodesModel')
    declared = {(e.tag, e.get('ID')): [(p.get('name'), p.get('type')) for p in e]
                for e in model}
    assert len(declared) == 12
    assert declared[('Action', 'Exploration')] == [('rwm', 'int'),
                                                   ('success_probability', 'double')]
    assert declared[('Action', 'Attraction')] == [('att', 'double'),
                                                  ('success_probability', 'double')]
    assert declared[('Condition', 'InvertedNeighbourCount')] == [('p', 'int'), ('w', 'double')]
    assert {module_id(s.module) for s in (*BEHAVIOUR_ENTRIES, *CONDITION_ENTRIES)} == {
        e.get('ID') for e in model}


@settings(max_examples=60, deadline=None)
@given(st.one_of(any_maple_trees(), general_trees()))
def test_every_tree_round_trips_through_the_xml(tree):
    assert from_btcpp_xml(to_btcpp_xml(tree)) == tree


def test_a_groot_name_attribute_and_another_tree_are_tolerated():
    text = to_btcpp_xml(TREE).replace('<ReactiveFallback>', '<ReactiveFallback name="b0">')
    text = text.replace('</root>', '<BehaviorTree ID="Other"><Sequence><Stop '
                        'success_probability="0"/></Sequence></BehaviorTree></root>')
    assert from_btcpp_xml(text) == TREE


def broken(old, new):
    return to_btcpp_xml(TREE).replace(old, new, 1)


B = 'root.children[0]'
CASES = [
    ('<root', 'xml: not well-formed XML'),
    (broken('BTCPP_format="4"', 'BTCPP_format="3"'), 'xml: expected <root BTCPP_format="4">'),
    (broken('main_tree_to_execute="MapleTree"', 'main_tree_to_execute="X"'),
     "xml: expected one <BehaviorTree> (main_tree_to_execute 'X'), found 0"),
    (broken('<TreeNodesModel>', '<Include/><TreeNodesModel>'), 'xml: unexpected <Include>'),
    (broken('<ReactiveFallback>', '<Parallel>').replace('</ReactiveFallback>', '</Parallel>'),
     f'{B}: unknown element <Parallel> (expected one of ReactiveFallback'),
    (broken('p="4"', 'p="4.5"'),
     f"{B}.children[0]: <NeighbourCount> port p: expected an integer in 0-10, got '4.5'"),
    (broken('w="2.5"', 'w="{eta}"'),
     f"{B}.children[0]: <NeighbourCount> port w: expected a real in [0, 20], got '{{eta}}'"),
    (broken(' w="2.5"', ''), f"{B}.children[0]: <NeighbourCount> misses port 'w'"),
    (broken('w="2.5"', 'w="2.5" q="1"'), f"{B}.children[0]: <NeighbourCount> has no port 'q' "
     f"(ports: p, w)"),
    (broken('success_probability="0" />', 'success_probability="2" />'),
     f'{B}.children[1]: <AntiPhototaxis> port success_probability: expected a real in [0, 1]'),
    (broken('<ReactiveFallback>', '<ReactiveFallback x="1">'),
     f"{B}: <ReactiveFallback> has no port 'x' (ports: none)"),
    (broken('<ReactiveFallback>', '<Inverter>').replace('</ReactiveFallback>', '</Inverter>'),
     f'{B}: <Inverter> needs exactly one child, got 2'),
]


@pytest.mark.parametrize('text, message', CASES, ids=[str(i) for i in range(len(CASES))])
def test_invalid_xml_names_the_node_and_element_at_fault(text, message):
    with pytest.raises(XmlFormatError) as raised:
        from_btcpp_xml(text)
    assert str(raised.value).startswith(message)


def test_an_empty_control_node_and_a_leaf_with_children_are_rejected():
    text = to_btcpp_xml(BehaviourTree(SequenceStar((ActionNode(Behaviour.STOP),))))
    with pytest.raises(XmlFormatError, match='^root: <Sequence> needs at least one child'):
        from_btcpp_xml(text.replace('<Stop success_probability="0" />', ''))
    with pytest.raises(XmlFormatError, match=r'^root\.children\[0\]: <Stop> is a leaf'):
        from_btcpp_xml(text.replace('<Stop success_probability="0" />',
                                    '<Stop success_probability="0"><Stop/></Stop>'))
