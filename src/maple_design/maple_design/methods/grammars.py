"""Write each design method's irace parameter file, generated from the module catalogue.

Every module code and every parameter domain comes from `maple_controller.modules.catalogue`;
the structure limits from the software values (`MAX_STATES`, `MAX_TRANSITIONS`,
`MAX_BRANCHES`); node-type codes from `NodeType`. Switches are AutoMoDe's and end
with a space, so irace's command line (switch + value of every active parameter, in file
order) is exactly the token string `automode_string.parse_software` reads.

- `chocolate`: the reference's 4-state, 4-transition grammar: `NumStates`, then per state i `S{i}`,
  its behaviour parameters, `NumConnections{i}`, and per transition j the target `N{i}x{j}`
  in 0..NumStates-2 (a dependent domain), the condition `C{i}x{j}` and its parameters.
- `maple`: the reference's grammar in the final `--nroot` format: root Sequence* (3), 1-4
  Selector (0) branches of two children, condition (6) then action (5), action success probability
  fixed to 0.
- The Study-3 variants (paper, Study 3; `TreeArchitecture`): `maple-icfn` (root Selector* (1),
  branches Sequence (2)); `maple-nd` (the left leaf is a condition (6) or a negation (4) whose
  only child is a condition, at node id `{i}00`); `maple-fl` (each leaf a condition or an
  action); `maple-cacc` (right leaf a condition or an action); `maple-sp` (the action's
  success probability rho tuned in [0, 1]).
- `dummy-foraging`: a one-state PFSM, exploration with tunable rwm. `dummy-aggregation`: a
  two-state PFSM, exploration (tunable rwm) until black floor (tunable beta), then stop; the
  stop state needs a transition (Chocolate's rule), so it has a fixed-probability one with
  beta fixed at the domain's lower bound 0, which never fires: stop is absorbing.

Parameter names follow the reference: module parameters are the catalogue's name in capitals
with the node suffix (`RWM0`, `ATT{i}1`); condition parameters that share a switch and a
domain share one irace parameter, named as in the reference (`P` for the floor and
fixed-probability beta, `B`/`W` for neighbour count xi/eta, `BI`/`WI` for the inverted one).
The action success probability is `Rho{id}`.

Domains are the catalogue's, so xi is 0..10 where the reference's files write 1..10;
everything else is identical to them (docs/reference-model.md, "Search spaces").
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from types import MappingProxyType

from maple_controller.modules.catalogue import (
    Behaviour,
    BEHAVIOUR_ENTRIES,
    Condition,
    CONDITION_ENTRIES,
    module_spec,
    ModuleSpec,
    ParameterType,
)
from maple_controller.modules.catalogue import Parameter as ModuleParameter
from maple_controller.software.behaviour_tree import MAX_BRANCHES, NodeType, TreeArchitecture
from maple_controller.software.state_machine import MAX_STATES, MAX_TRANSITIONS, target_code
from maple_design.race.expressions import Expression
from maple_design.race.parameter_file import format_parameters
from maple_design.race.parameter_space import (
    Categorical,
    Integer,
    Parameter,
    ParameterSpace,
    Real,
)

_CONDITION_NAMES: MappingProxyType[Condition, tuple[str, ...]] = MappingProxyType({
    Condition.BLACK_FLOOR: ('P',), Condition.GRAY_FLOOR: ('P',), Condition.WHITE_FLOOR: ('P',),
    Condition.NEIGHBOUR_COUNT: ('B', 'W'), Condition.INVERTED_NEIGHBOUR_COUNT: ('BI', 'WI'),
    Condition.FIXED_PROBABILITY: ('P',),
})
"""The reference's irace name prefix of each condition parameter, in catalogue order."""

SUCCESS_PROBABILITY = replace(
    module_spec(Condition.FIXED_PROBABILITY).parameter('p'), symbol='rho')
"""rho of variant SP: a probability, so the domain of the fixed-probability condition's beta."""

NEVER = module_spec(Condition.FIXED_PROBABILITY).parameter('p').low
"""The fixed-probability beta that never fires (the lower bound, 0)."""


class GrammarError(ValueError):
    """An unknown grammar name (names the known ones), or an inconsistent catalogue."""


@dataclass(frozen=True)
class _Group:
    """One irace parameter shared by the modules `codes` (same switch and same domain)."""

    prefix: str
    parameter: ModuleParameter
    codes: tuple[int, ...]


def _groups(specs: Sequence[ModuleSpec],
            prefixes: Callable[[ModuleSpec], tuple[str, ...]]) -> tuple[_Group, ...]:
    """Merge module parameters with the same irace prefix, in order of first appearance."""
    merged: dict[str, _Group] = {}
    for spec in specs:
        for prefix, parameter in zip(prefixes(spec), spec.parameters, strict=True):
            group = merged.get(prefix, _Group(prefix, parameter, ()))
            if group.parameter != parameter:
                raise GrammarError(f'irace parameter {prefix}: {spec.name} has another domain')
            merged[prefix] = replace(group, codes=(*group.codes, spec.code))
    return tuple(merged.values())


def _behaviour_groups() -> tuple[_Group, ...]:
    return _groups(BEHAVIOUR_ENTRIES, lambda spec: tuple(p.name.upper() for p in spec.parameters))


def _condition_groups() -> tuple[_Group, ...]:
    return _groups(CONDITION_ENTRIES, lambda spec: _CONDITION_NAMES[spec.module])


def _when(condition: str | None) -> Expression | None:
    return None if condition is None else Expression.parse(condition)


def _is_one_of(name: str, codes: Sequence[int]) -> str:
    if len(codes) == 1:
        return f'{name} == {codes[0]}'
    return f'{name} %in% c({", ".join(str(code) for code in codes)})'


def _choice(name: str, switch: str, codes: Sequence[int], condition: str | None) -> Categorical:
    """A categorical of codes; with one code it is fixed (not counted in d)."""
    return Categorical(name, f'{switch} ', tuple(str(int(code)) for code in codes),
                       _when(condition))


def _numerical(name: str, switch: str, parameter: ModuleParameter,
               condition: str | None) -> Integer | Real:
    if parameter.kind is ParameterType.INTEGER:
        return Integer(name, f'{switch} ', int(parameter.low), int(parameter.high),
                       condition=_when(condition))
    return Real(name, f'{switch} ', parameter.low, parameter.high, condition=_when(condition))


def _module_parameters(groups: Sequence[_Group], chooser: str, suffix: str,
                       codes: Sequence[int] | None = None) -> list[Parameter]:
    """The parameters of the modules `chooser` may pick (all, or only `codes`)."""
    chosen = []
    for group in groups:
        allowed = tuple(c for c in group.codes if codes is None or c in codes)
        if allowed:
            switch = f'--{group.parameter.name}{suffix}'
            chosen.append(_numerical(f'{group.prefix}{suffix}', switch, group.parameter,
                                     _is_one_of(chooser, allowed)))
    return chosen


# Chocolate ----------------------------------------------------------------------------------

def chocolate_parameters() -> tuple[Parameter, ...]:
    """The Chocolate PFSM space (1-4 states, 1-4 transitions each), 133 lines."""
    parameters: list[Parameter] = [Integer('NumStates', '--nstates ', 1, MAX_STATES)]
    for state in range(MAX_STATES):
        parameters += _state_parameters(state)
    return tuple(parameters)


def _state_parameters(state: int) -> list[Parameter]:
    behaviour = f'S{state}'
    parameters: list[Parameter] = [
        _choice(behaviour, f'--s{state}', tuple(Behaviour), f'NumStates > {state}')]
    parameters += _module_parameters(_behaviour_groups(), behaviour, str(state))
    connections = f'NumConnections{state}'
    parameters.append(Integer(connections, f'--n{state} ', 1, MAX_TRANSITIONS,
                              condition=_when(f'NumStates > {max(state, 1)}')))
    for number in range(MAX_TRANSITIONS):
        suffix, active = f'{state}x{number}', f'{connections} > {number}'
        # A target is an index among the other states, so at most NumStates - 2.
        parameters.append(Integer(f'N{suffix}', f'--n{suffix} ', 0,
                                  Expression.parse('NumStates-2'), condition=_when(active)))
        parameters.append(_choice(f'C{suffix}', f'--c{suffix}', tuple(Condition), active))
        parameters += _module_parameters(_condition_groups(), f'C{suffix}', suffix)
    return parameters


# Behaviour trees ----------------------------------------------------------------------------

@dataclass(frozen=True)
class TreeShape:
    """The node types a tree grammar allows (paper, Study 3).

    Attributes:
        root: the root's type. branch: the type of the 1-4 branches under it.
        left: the node types the left leaf may take. right: those of the right leaf.
        tuned_success_probability: actions' rho is tuned in [0, 1] (SP), else fixed to 0.
    """

    root: NodeType
    branch: NodeType
    left: tuple[NodeType, ...]
    right: tuple[NodeType, ...]
    tuned_success_probability: bool = False


_COND, _ACT, _NEG = NodeType.CONDITION, NodeType.ACTION, NodeType.NEGATION
_SEQ_STAR, _SEL = NodeType.SEQUENCE_STAR, NodeType.SELECTOR
TREE_SHAPES: MappingProxyType[TreeArchitecture, TreeShape] = MappingProxyType({
    TreeArchitecture.MAPLE: TreeShape(_SEQ_STAR, _SEL, (_COND,), (_ACT,)),
    TreeArchitecture.ICFN: TreeShape(NodeType.SELECTOR_STAR, NodeType.SEQUENCE, (_COND,), (_ACT,)),
    TreeArchitecture.ND: TreeShape(_SEQ_STAR, _SEL, (_NEG, _COND), (_ACT,)),
    TreeArchitecture.FL: TreeShape(_SEQ_STAR, _SEL, (_ACT, _COND), (_ACT, _COND)),
    TreeArchitecture.CA_CC: TreeShape(_SEQ_STAR, _SEL, (_COND,), (_ACT, _COND)),
    TreeArchitecture.SP: TreeShape(_SEQ_STAR, _SEL, (_COND,), (_ACT,), True),
})
"""The grammar of Maple and of each Study-3 variant."""


def tree_parameters(architecture: TreeArchitecture) -> tuple[Parameter, ...]:
    """The space of Maple or one of its variants, in the `--nroot` string's token order.

    Args:
        architecture: Maple or a Study-3 variant.

    Returns:
        The parameters, parents before children.
    """
    shape = TREE_SHAPES[architecture]
    parameters: list[Parameter] = [_choice('RootNode', '--nroot', (shape.root,), None),
                                   Integer('NumChildsRoot', '--nchildroot ', 1, MAX_BRANCHES)]
    for index in range(MAX_BRANCHES):
        branch = f'N{index}'
        parameters.append(_choice(branch, f'--n{index}', (shape.branch,),
                                  f'NumChildsRoot > {index}'))
        in_branch = f'{branch} == {int(shape.branch)}'
        parameters.append(_choice(f'NumChilds{index}', f'--nchild{index}', (2,), in_branch))
        for side, kinds in enumerate((shape.left, shape.right)):
            parameters += _leaf(f'{index}{side}', kinds, in_branch,
                                shape.tuned_success_probability)
    return tuple(parameters)


def _leaf(node: str, kinds: tuple[NodeType, ...], active: str, tuned: bool) -> list[Parameter]:
    kind = f'N{node}'
    parameters: list[Parameter] = [_choice(kind, f'--n{node}', kinds, active)]
    if _NEG in kinds:
        negated = f'{kind} == {int(_NEG)}'
        parameters.append(_choice(f'NumChilds{node}', f'--nchild{node}', (1,), negated))
        parameters.append(_choice(f'N{node}0', f'--n{node}0', (_COND,), negated))
        parameters += _condition_node(f'{node}0', f'N{node}0 == {int(_COND)}')
    if _COND in kinds:
        parameters += _condition_node(node, f'{kind} == {int(_COND)}')
    if _ACT in kinds:
        parameters += _action_node(node, f'{kind} == {int(_ACT)}', tuned)
    return parameters


def _condition_node(node: str, active: str) -> list[Parameter]:
    chooser = f'C{node}'
    return [_choice(chooser, f'--c{node}', tuple(Condition), active),
            *_module_parameters(_condition_groups(), chooser, node)]


def _action_node(node: str, active: str, tuned: bool) -> list[Parameter]:
    chooser = f'A{node}'
    rho = (_numerical(f'Rho{node}', f'--p{node}', SUCCESS_PROBABILITY, active) if tuned
           else _choice(f'Rho{node}', f'--p{node}', (int(SUCCESS_PROBABILITY.low),), active))
    return [_choice(chooser, f'--a{node}', tuple(Behaviour), active),
            *_module_parameters(_behaviour_groups(), chooser, node), rho]


# Dummies ------------------------------------------------------------------------------------

def dummy_foraging_parameters() -> tuple[Parameter, ...]:
    """The foraging dummy (paper, "Dummy control software"): exploration, rwm tuned."""
    explore = (int(Behaviour.EXPLORATION),)
    return (_choice('NumStates', '--nstates', (1,), None),
            _choice('S0', '--s0', explore, None),
            *_module_parameters(_behaviour_groups(), 'S0', '0', explore))


def dummy_aggregation_parameters() -> tuple[Parameter, ...]:
    """The aggregation dummy: exploration until black floor, then stop for good.

    rwm and the black floor's beta are tuned; stop's only transition is a fixed-probability
    one with beta 0, which never fires (see the module docstring).
    """
    explore, stop = (int(Behaviour.EXPLORATION),), (int(Behaviour.STOP),)
    black, never = (int(Condition.BLACK_FLOOR),), (int(Condition.FIXED_PROBABILITY),)
    never_value = Categorical('P1x0', '--p1x0 ', (format(NEVER, 'g'),), _when('C1x0 == 5'))
    return (_choice('NumStates', '--nstates', (2,), None),
            _choice('S0', '--s0', explore, None),
            *_module_parameters(_behaviour_groups(), 'S0', '0', explore),
            _choice('NumConnections0', '--n0', (1,), None),
            _choice('N0x0', '--n0x0', (target_code(0, 1),), None),
            _choice('C0x0', '--c0x0', black, None),
            *_module_parameters(_condition_groups(), 'C0x0', '0x0', black),
            _choice('S1', '--s1', stop, None),
            _choice('NumConnections1', '--n1', (1,), None),
            _choice('N1x0', '--n1x0', (target_code(1, 0),), None),
            _choice('C1x0', '--c1x0', never, None), never_value)


# Registry -----------------------------------------------------------------------------------

@dataclass(frozen=True)
class _Grammar:
    description: str
    parameters: Callable[[], tuple[Parameter, ...]]


def _tree(architecture: TreeArchitecture) -> Callable[[], tuple[Parameter, ...]]:
    return lambda: tree_parameters(architecture)


_GRAMMARS: MappingProxyType[str, _Grammar] = MappingProxyType({
    'chocolate': _Grammar('Chocolate PFSM, the reference grammar', chocolate_parameters),
    'maple': _Grammar('Maple behaviour tree, the reference grammar',
                      _tree(TreeArchitecture.MAPLE)),
    'maple-icfn': _Grammar('Maple variant ICFN, inverted control-flow nodes',
                           _tree(TreeArchitecture.ICFN)),
    'maple-nd': _Grammar('Maple variant ND, optional negation above the condition',
                         _tree(TreeArchitecture.ND)),
    'maple-fl': _Grammar('Maple variant FL, free leaves', _tree(TreeArchitecture.FL)),
    'maple-cacc': _Grammar('Maple variant CA|CC, right leaf a condition or an action',
                           _tree(TreeArchitecture.CA_CC)),
    'maple-sp': _Grammar('Maple variant SP, tuned action success probability',
                         _tree(TreeArchitecture.SP)),
    'dummy-foraging': _Grammar('foraging dummy: exploration', dummy_foraging_parameters),
    'dummy-aggregation': _Grammar('aggregation dummy: exploration until black floor, then stop',
                                  dummy_aggregation_parameters),
})

GRAMMAR_NAMES: tuple[str, ...] = tuple(_GRAMMARS)
"""The names `grammar_text` knows."""


def grammar_space(name: str) -> ParameterSpace:
    """Return the search space of grammar `name` (2 decimal digits, as AutoMoDe).

    Raises:
        GrammarError: naming the unknown grammar and the known ones.
    """
    if name not in _GRAMMARS:
        raise GrammarError(f'unknown grammar {name!r} (known: {", ".join(GRAMMAR_NAMES)})')
    return ParameterSpace(_GRAMMARS[name].parameters())


def grammar_text(name: str) -> str:
    """Return the irace parameter file of grammar `name`, with a two-line comment header.

    Args:
        name: one of `GRAMMAR_NAMES`.

    Returns:
        The file text; `parse_parameters` reads it back equal to `grammar_space(name)`.

    Raises:
        GrammarError: naming the unknown grammar and the known ones.
    """
    space = grammar_space(name)
    header = (f'# {name}: {_GRAMMARS[name].description}\n'
              '# generated from maple_controller.modules.catalogue by maple_design.methods\n')
    return header + format_parameters(space)
