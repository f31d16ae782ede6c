"""The registry of design methods and the map from a configuration to control software.

A configuration becomes software the way irace and AutoMoDe do it: the command
line is the switch and value of every active parameter, in grammar order, and that string is
parsed by `automode_string.parse_software`; a tree is then checked against its architecture
(`behaviour_tree.validate`). This is the in-process target runner's first half: no process, no
stdout parsing.

Methods (docs/reference-model.md, "Architectures"): `maple` and its Study-3 variants
`maple-icfn`, `maple-nd`, `maple-fl`, `maple-cacc`, `maple-sp`; `chocolate`; `dummy`, which
depends on the mission (`for_objective('foraging')` gives `dummy-foraging`, `'aggregation'`
gives `dummy-aggregation`); `evostick`, designed by `evostick.evolve` rather than by a grammar.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import enum
from types import MappingProxyType

from maple_controller.software import ControlSoftware
from maple_controller.software.automode_string import BT_SWITCH, FSM_SWITCH, parse_software
from maple_controller.software.behaviour_tree import BehaviourTree, TreeArchitecture, validate
from maple_controller.software.neural_network import NeuralNetwork
from maple_controller.software.parameters import canonical_number, parse_number
from maple_controller.software.state_machine import StateMachine
from maple_design.methods.grammars import grammar_text
from maple_design.race.parameter_file import parse_parameters
from maple_design.race.parameter_space import (
    Configuration,
    DEFAULT_DIGITS,
    Integer,
    Levelled,
    Parameter,
    ParameterSpace,
    Value,
)


class MethodError(ValueError):
    """An unknown method or objective (names the known ones), or a method used the wrong way."""


@enum.unique
class SoftwareKind(enum.Enum):
    """The control architecture a method designs."""

    BEHAVIOUR_TREE = BehaviourTree
    STATE_MACHINE = StateMachine
    NEURAL_NETWORK = NeuralNetwork


@enum.unique
class Optimiser(enum.Enum):
    """How a method searches its space."""

    ITERATED_RACE = 'iterated F-race'
    EVOLUTION = 'EvoStick evolutionary algorithm'


def command_line(space: ParameterSpace, configuration: Configuration) -> str:
    """Return irace's command line of a configuration: `switch + value` per active parameter.

    Args:
        space: the space the configuration belongs to.
        configuration: its values (None where inactive).

    Returns:
        The parameters' texts in file order, joined by spaces; numbers printed as
        `canonical_number` prints them (4, 0.57), which is how R prints rounded values.
    """
    words = []
    for parameter, value in zip(space.parameters, configuration.values, strict=True):
        if value is not None:
            text = value if isinstance(value, str) else canonical_number(value)
            words.append(f'{parameter.switch}{text}'.strip())
    return ' '.join(words)


def configuration_from_command_line(space: ParameterSpace, text: str) -> Configuration:
    """Return the configuration whose command line is `text` (the inverse of `command_line`).

    Reads a reference controller string as a point of a grammar whose switches are
    one token ending with a space and whose parents come before their children.

    Args:
        space: the space.
        text: the tokens, with or without a leading `--fsm-config` / `--bt-config`.

    Returns:
        The validated configuration.

    Raises:
        MethodError: naming the token at fault and the parameter expected there.
        ConfigurationError: if the values read break a domain or a forbidden rule.
    """
    tokens = text.split()
    tokens = tokens[1:] if tokens[:1] in ([FSM_SWITCH], [BT_SWITCH]) else tokens
    values: dict[str, Value] = dict.fromkeys(space.names)
    position = 0
    for parameter in space.parameters:
        if not space.is_active(parameter, values):
            continue
        switch = parameter.switch.strip()
        if tokens[position:position + 1] != [switch] or position + 1 >= len(tokens):
            raise MethodError(f'token {position}: expected {switch} and a value '
                              f'(parameter {parameter.name})')
        values[parameter.name] = _value_from_text(parameter, tokens[position + 1], position + 1)
        position += 2
    if position != len(tokens):
        raise MethodError(f'token {position} {tokens[position]!r}: no active parameter left')
    return space.configuration(values)


def _value_from_text(parameter: Parameter, text: str, position: int) -> Value:
    if isinstance(parameter, Levelled):
        if text not in parameter.values:
            raise MethodError(f'token {position} {text!r}: parameter {parameter.name} takes '
                              f'one of {", ".join(parameter.values)}')
        return text
    value = parse_number(text, integer=isinstance(parameter, Integer))
    if value is None:
        kind = 'an integer' if isinstance(parameter, Integer) else 'a real'
        raise MethodError(f'token {position} {text!r}: parameter {parameter.name} is {kind}')
    return int(value) if isinstance(parameter, Integer) else float(value)


@dataclass(frozen=True)
class DesignMethod:
    """A design method: what it designs, its search space and how a point becomes software.

    Attributes:
        name: the registry name, e.g. `maple-nd`.
        kind: the control architecture of the software it designs.
        optimiser: iterated F-race over `grammar`, or EvoStick's evolution.
        description: one line for listings.
        grammar: the irace parameter file text, or None (EvoStick; the unresolved dummy).
        tree_architecture: the structure its trees must have, for tree methods.
        objectives: (objective name, method) pairs of a mission-dependent method (the dummy).
        digits: decimal places of real parameters, unless the grammar's `[global]` sets them.
        space: the parsed grammar, or None.
    """

    name: str
    kind: SoftwareKind
    optimiser: Optimiser
    description: str
    grammar: str | None = None
    tree_architecture: TreeArchitecture | None = None
    objectives: tuple[tuple[str, DesignMethod], ...] = ()
    digits: int = DEFAULT_DIGITS
    space: ParameterSpace | None = field(init=False, compare=False, repr=False)

    def __post_init__(self) -> None:
        """Parse the grammar (a fault in it is a programming error: ParameterFileError)."""
        space = None if self.grammar is None else parse_parameters(self.grammar, self.name,
                                                                   self.digits)
        object.__setattr__(self, 'space', space)

    def for_objective(self, objective: str) -> DesignMethod:
        """Return the method to use on a mission whose objective is called `objective`.

        Raises:
            MethodError: if the method depends on the mission and knows no such objective.
        """
        if not self.objectives:
            return self
        known = dict(self.objectives)
        if objective not in known:
            raise MethodError(f'method {self.name} has no variant for objective {objective!r} '
                              f'(known: {", ".join(known)})')
        return known[objective]

    def software_from_configuration(self, configuration: Configuration) -> ControlSoftware:
        """Return the control software a configuration of `space` stands for.

        Args:
            configuration: a point of `space`.

        Returns:
            The software, of `kind` and (trees) of `tree_architecture`.

        Raises:
            MethodError: if the method has no grammar (EvoStick, or the dummy before
                `for_objective`).
            ConfigurationError: if the configuration is not a point of `space`.
            SoftwareError: if the software it stands for is invalid (a grammar bug).
        """
        if self.space is None:
            how = ('resolve it with for_objective(<mission objective>)' if self.objectives
                   else 'it is designed by evostick.evolve')
            raise MethodError(f'method {self.name} has no search space of its own: {how}')
        self.space.validate(configuration)
        software = parse_software(command_line(self.space, configuration))
        if not isinstance(software, self.kind.value):
            raise MethodError(f'method {self.name}: the grammar gave a {type(software).__name__}')
        if isinstance(software, BehaviourTree) and self.tree_architecture is not None:
            validate(software, self.tree_architecture)
        return software


def _tree_method(name: str, architecture: TreeArchitecture, description: str) -> DesignMethod:
    return DesignMethod(name, SoftwareKind.BEHAVIOUR_TREE, Optimiser.ITERATED_RACE, description,
                        grammar_text(name), architecture)


def _state_machine_method(name: str, description: str) -> DesignMethod:
    return DesignMethod(name, SoftwareKind.STATE_MACHINE, Optimiser.ITERATED_RACE, description,
                        grammar_text(name))


def _dummy() -> DesignMethod:
    foraging = _state_machine_method('dummy-foraging', 'foraging dummy: exploration (rwm tuned)')
    aggregation = _state_machine_method(
        'dummy-aggregation', 'aggregation dummy: exploration until black floor, then stop')
    return DesignMethod('dummy', SoftwareKind.STATE_MACHINE, Optimiser.ITERATED_RACE,
                        "the paper's dummy control software of the mission (tuned with 1k runs)",
                        objectives=(('foraging', foraging), ('aggregation', aggregation)))


def _registry() -> MappingProxyType[str, DesignMethod]:
    methods = (
        _tree_method('maple', TreeArchitecture.MAPLE, 'Maple: behaviour trees'),
        _tree_method('maple-icfn', TreeArchitecture.ICFN, 'Maple variant ICFN'),
        _tree_method('maple-nd', TreeArchitecture.ND, 'Maple variant ND'),
        _tree_method('maple-fl', TreeArchitecture.FL, 'Maple variant FL'),
        _tree_method('maple-cacc', TreeArchitecture.CA_CC, 'Maple variant CA|CC'),
        _tree_method('maple-sp', TreeArchitecture.SP, 'Maple variant SP'),
        _state_machine_method('chocolate', 'Chocolate: probabilistic FSMs'),
        _dummy(),
        DesignMethod('evostick', SoftwareKind.NEURAL_NETWORK, Optimiser.EVOLUTION,
                     'EvoStick: evolved single-layer neural network'),
    )
    return MappingProxyType({method.name: method for method in methods})


METHODS: MappingProxyType[str, DesignMethod] = _registry()
"""Every design method by name."""


def method_by_name(name: str, objective: str | None = None) -> DesignMethod:
    """Return the method called `name`, resolved for the mission objective if given.

    Args:
        name: a key of `METHODS`.
        objective: the mission's objective name (`Mission.objective.name`), which picks the
            dummy's variant; None leaves a mission-dependent method unresolved.

    Returns:
        The method.

    Raises:
        MethodError: naming the unknown method (or objective) and the known ones.
    """
    if name not in METHODS:
        raise MethodError(f'unknown method {name[:40]!r} (known: {", ".join(METHODS)})')
    method = METHODS[name]
    return method if objective is None else method.for_objective(objective)
