from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from maple_controller.execution.kinds import executor_for
from maple_controller.execution.networks.compile import CompiledNetworks
from maple_controller.execution.state_machines.compile import (
    compile_state_machines,
    CompiledStateMachines,
)
from maple_controller.execution.tables import CompileError, NO_MODULE
from maple_controller.execution.trees.compile import compile_trees, CompiledTrees, flatten_tree
from maple_controller.modules.catalogue import Behaviour, Condition
from maple_controller.software.automode_string import parse_software
from maple_controller.software.behaviour_tree import NodeType
from maple_controller.software.neural_network import NeuralNetwork
from support.software import general_trees, state_machines

FSM_EXAMPLE = ('--nstates 2 --s0 0 --rwm0 4 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.57 --s1 2 '
               '--n1 1 --n1x0 0 --c1x0 2 --p1x0 0.57')
BT_EXAMPLE = ('--nroot 3 --nchildroot 1 --n0 0 --nchild0 2 --n00 6 --c00 5 --p00 0.26 '
              '--n01 5 --a01 1 --p01 0')
MAPLE_2 = ('--nroot 3 --nchildroot 2 --n0 0 --nchild0 2 --n00 6 --c00 3 --p00 4 --w00 2.5 '
           '--n01 5 --a01 0 --rwm01 7 --p01 0 --n1 0 --nchild1 2 --n10 6 --c10 0 --p10 0.3 '
           '--n11 5 --a11 4 --att11 2.5 --p11 0')


def test_a_maple_tree_compiles_to_preorder_node_tables():
    trees = compile_trees([parse_software(MAPLE_2)])
    assert isinstance(trees, CompiledTrees)
    assert trees.paths[0] == (
        'root', 'root.children[0]', 'root.children[0].children[0]',
        'root.children[0].children[1]', 'root.children[1]', 'root.children[1].children[0]',
        'root.children[1].children[1]')
    assert trees.num_nodes == 8  # seven nodes and the sink
    assert trees.node_type[0].tolist() == [3, 0, 6, 5, 0, 6, 5, -1]
    assert trees.module[0].tolist() == [NO_MODULE, NO_MODULE, Condition.NEIGHBOUR_COUNT,
                                        Behaviour.EXPLORATION, NO_MODULE, Condition.BLACK_FLOOR,
                                        Behaviour.ATTRACTION, NO_MODULE]
    assert trees.p[0, 2] == 4.0 and trees.w[0, 2] == 2.5 and trees.p[0, 5] == 0.3
    assert trees.parameter[0, 3] == 7.0 and trees.parameter[0, 6] == 2.5
    root_level, branch_level = trees.levels
    assert root_level.node.tolist() == [0] and root_level.children.tolist() == [[1, 4]]
    assert root_level.remembers.tolist() == [True]
    assert root_level.carries_on_success.tolist() == [True]
    assert branch_level.node.tolist() == [1, 4]
    assert branch_level.children.tolist() == [[2, 3], [5, 6]]
    assert branch_level.carries_on_success.tolist() == [False, False]


def test_smaller_trees_are_padded_and_absent_children_point_at_the_sink():
    trees = compile_trees([parse_software(BT_EXAMPLE), parse_software(MAPLE_2)])
    sink = trees.num_nodes - 1
    assert trees.node_type[0, 4:].tolist() == [-1] * 4
    root_level = trees.levels[0]
    assert root_level.episode.tolist() == [0, 1]
    assert root_level.children.tolist() == [[1, sink], [1, 4]]
    assert root_level.num_children.tolist() == [1, 2]


@settings(max_examples=60, deadline=None)
@given(st.lists(general_trees(), min_size=2, max_size=4), st.data())
def test_an_episode_compiles_to_the_same_rows_alone_and_in_a_batch(trees, data):
    batch = compile_trees(trees)
    episode = data.draw(st.integers(0, len(trees) - 1))
    alone = compile_trees([trees[episode]])
    count = len(flatten_tree(trees[episode]))
    for field in ('node_type', 'module', 'parameter', 'p', 'w', 'success_probability'):
        np.testing.assert_array_equal(getattr(batch, field)[episode, :count],
                                      getattr(alone, field)[0, :count])
    assert batch.paths[episode] == alone.paths[0]


def test_a_state_machine_compiles_to_state_and_transition_tables():
    machines = compile_state_machines([parse_software(FSM_EXAMPLE)])
    assert isinstance(machines, CompiledStateMachines)
    assert machines.behaviour.tolist() == [[Behaviour.EXPLORATION, Behaviour.PHOTOTAXIS]]
    assert machines.parameter.tolist() == [[4.0, 0.0]]
    assert machines.num_transitions.tolist() == [[1, 1]]
    assert machines.condition.tolist() == [[[Condition.BLACK_FLOOR], [Condition.WHITE_FLOOR]]]
    assert machines.target.tolist() == [[[1], [0]]]
    assert machines.p.tolist() == [[[0.57], [0.57]]]


@settings(max_examples=60, deadline=None)
@given(st.lists(state_machines(), min_size=1, max_size=4))
def test_state_machine_tables_list_every_transition_with_its_target(machines):
    compiled = compile_state_machines(machines)
    for episode, machine in enumerate(machines):
        for index, state in enumerate(machine.states):
            assert compiled.behaviour[episode, index] == state.behaviour
            count = len(state.transitions)
            assert compiled.num_transitions[episode, index] == count
            targets = [t.target for t in state.transitions]
            assert compiled.target[episode, index, :count].tolist() == targets
            assert (compiled.condition[episode, index, count:] == NO_MODULE).all()
        assert (compiled.behaviour[episode, len(machine.states):] == NO_MODULE).all()


def test_networks_compile_to_weight_matrices():
    weights = tuple(float(i % 11) - 5.0 for i in range(50))
    networks = executor_for([NeuralNetwork(weights)]).compiled
    assert isinstance(networks, CompiledNetworks)
    np.testing.assert_array_equal(networks.input_weights[0, 1], weights[24:48])
    np.testing.assert_array_equal(networks.biases[0], weights[48:])


def test_batches_of_mixed_kinds_are_rejected_naming_the_episode():
    software = [parse_software(BT_EXAMPLE), parse_software(FSM_EXAMPLE)]
    with pytest.raises(CompileError, match=r'^software\[1\]: expected BehaviourTree'):
        executor_for(software)
    with pytest.raises(CompileError, match='at least one'):
        executor_for([])
    with pytest.raises(CompileError, match=r'^software\[0\]: expected control software'):
        executor_for(['--nstates 1'])


def test_node_types_of_the_tables_are_the_string_codes():
    trees = compile_trees([parse_software(BT_EXAMPLE)])
    assert trees.node_type[0, :3].tolist() == [NodeType.SEQUENCE_STAR, NodeType.SELECTOR,
                                               NodeType.CONDITION]
