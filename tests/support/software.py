"""Hypothesis strategies of valid control software: Maple trees of each architecture, general
trees, Chocolate PFSMs and EvoStick networks."""

from __future__ import annotations

from hypothesis import strategies as st

from maple_controller.modules.catalogue import (
    Behaviour,
    Condition,
    module_spec,
    Parameter,
    ParameterType,
)
from maple_controller.software.behaviour_tree import (
    ActionNode,
    BehaviourTree,
    ConditionNode,
    Negation,
    Selector,
    SelectorStar,
    Sequence,
    SequenceStar,
    TreeArchitecture,
)
from maple_controller.software.neural_network import NeuralNetwork, NUM_WEIGHTS
from maple_controller.software.state_machine import State, StateMachine, Transition

# Written out independently of behaviour_tree's own table: (root, branch, left, right, rho).
C, N, A = 'condition', 'negated', 'action'
SHAPES = {
    TreeArchitecture.MAPLE: (SequenceStar, Selector, (C,), (A,), False),
    TreeArchitecture.ICFN: (SelectorStar, Sequence, (C,), (A,), False),
    TreeArchitecture.ND: (SequenceStar, Selector, (C, N), (A,), False),
    TreeArchitecture.FL: (SequenceStar, Selector, (C, A), (C, A), False),
    TreeArchitecture.CA_CC: (SequenceStar, Selector, (C,), (C, A), False),
    TreeArchitecture.SP: (SequenceStar, Selector, (C,), (A,), True),
}


def values(parameter: Parameter) -> st.SearchStrategy[float]:
    if parameter.kind is ParameterType.INTEGER:
        return st.integers(int(parameter.low), int(parameter.high)).map(float)
    return st.floats(parameter.low, parameter.high, allow_nan=False)


def parameters_of(module: Behaviour | Condition) -> st.SearchStrategy[tuple]:
    spec = module_spec(module)
    names = tuple(parameter.name for parameter in spec.parameters)
    return st.tuples(*(values(p) for p in spec.parameters)).map(
        lambda vs: tuple(zip(names, vs, strict=True)))


def conditions() -> st.SearchStrategy[ConditionNode]:
    return st.sampled_from(Condition).flatmap(
        lambda c: parameters_of(c).map(lambda ps: ConditionNode(c, ps)))


def actions(with_rho: bool = False) -> st.SearchStrategy[ActionNode]:
    rho = st.floats(0.0, 1.0, allow_nan=False) if with_rho else st.just(0.0)
    return st.sampled_from(Behaviour).flatmap(
        lambda b: st.tuples(parameters_of(b), rho).map(lambda pr: ActionNode(b, *pr)))


def leaves(kinds: tuple[str, ...], with_rho: bool) -> st.SearchStrategy:
    options = {C: conditions(), N: conditions().map(Negation), A: actions(with_rho)}
    return st.one_of(*(options[kind] for kind in kinds))


@st.composite
def maple_trees(draw: st.DrawFn, architecture: TreeArchitecture = TreeArchitecture.MAPLE,
                ) -> BehaviourTree:
    """Any tree with the restricted structure of `architecture` (1-4 branches of 2 leaves)."""
    root, branch, left, right, with_rho = SHAPES[architecture]
    count = draw(st.integers(1, 4))
    branches = tuple(branch((draw(leaves(left, with_rho)), draw(leaves(right, with_rho))))
                     for _ in range(count))
    return BehaviourTree(root(branches))


def any_maple_trees() -> st.SearchStrategy[BehaviourTree]:
    return st.sampled_from(TreeArchitecture).flatmap(maple_trees)


COMPOSITE_CLASSES = (Selector, SelectorStar, Sequence, SequenceStar)


def _controls(children: st.SearchStrategy) -> st.SearchStrategy:
    composite = st.tuples(st.sampled_from(COMPOSITE_CLASSES),
                          st.lists(children, min_size=1, max_size=4)).map(
        lambda kc: kc[0](tuple(kc[1])))
    return st.one_of(composite, children.map(Negation))


def general_trees() -> st.SearchStrategy[BehaviourTree]:
    """Any well-formed tree with a control-flow root (what the AutoMoDe string can write)."""
    nodes = st.recursive(st.one_of(conditions(), actions(with_rho=True)), _controls,
                         max_leaves=10)
    return _controls(nodes).map(BehaviourTree)


@st.composite
def state_machines(draw: st.DrawFn) -> StateMachine:
    """Any Chocolate PFSM: 1-4 states; with 2+, 1-4 transitions each to another state."""
    count = draw(st.integers(1, 4))
    states = []
    for index in range(count):
        behaviour = draw(st.sampled_from(Behaviour))
        edges = []
        for _ in range(draw(st.integers(1, 4)) if count > 1 else 0):
            condition = draw(st.sampled_from(Condition))
            target = draw(st.sampled_from([s for s in range(count) if s != index]))
            edges.append(Transition(condition, draw(parameters_of(condition)), target))
        states.append(State(behaviour, draw(parameters_of(behaviour)), tuple(edges)))
    return StateMachine(tuple(states))


def neural_networks() -> st.SearchStrategy[NeuralNetwork]:
    weight = st.floats(-5.0, 5.0, allow_nan=False)
    return st.lists(weight, min_size=NUM_WEIGHTS, max_size=NUM_WEIGHTS).map(
        lambda ws: NeuralNetwork(tuple(ws)))


def any_software() -> st.SearchStrategy:
    return st.one_of(any_maple_trees(), general_trees(), state_machines(), neural_networks())
