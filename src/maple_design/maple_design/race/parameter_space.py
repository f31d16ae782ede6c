"""Typed irace parameters, their activation conditions and dependent domains, and the space.

irace's parameter files: categorical, ordinal, integer and real parameters
(the last two optionally on a log scale), an activation condition per parameter, bounds that may
be expressions over other parameters (a transition target in 0..NumStates-2), and forbidden
rules. Real values are rounded to `digits` decimal places: irace's `digits` counts decimals,
not significant digits; AutoMoDe uses 2.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
import re
from types import MappingProxyType
from typing import ClassVar, Union

from maple_design.race.expressions import Expression, KEYWORDS

Value = Union[str, int, float, None]
Bound = Union[int, float, Expression]
DEFAULT_DIGITS = 2
"""Decimal places of real parameters here, as AutoMoDe's scenarios."""
IRACE_DIGITS = 4
"""irace's own default (3.5 scenario option `digits`, 4.x `[global] digits`)."""
MAX_DIGITS = 15
"""The most decimal places a space takes (a float64 holds about 15 decimal digits)."""
_NAME = re.compile(r'[A-Za-z_.][A-Za-z0-9_.]*\Z')
_FORBIDDEN_TEXT = ('"', '\n', '\r')


class SpaceError(ValueError):
    """An invalid parameter or space; the message names the parameter at fault."""


class ConfigurationError(ValueError):
    """A configuration that does not fit the space; the message names the parameter."""


def _check_name_and_switch(name: str, switch: str) -> None:
    if not _NAME.match(name) or name in KEYWORDS:
        raise SpaceError(f'parameter {name!r}: a name is a letter, "_" or "." then letters, '
                         f'digits, "_" or "." (and not TRUE, FALSE, NA)')
    if any(bad in switch for bad in _FORBIDDEN_TEXT):
        raise SpaceError(f'parameter {name}: the switch {switch!r} may not contain \'"\' or '
                         'line breaks')


def _check_levels(name: str, values: tuple[str, ...]) -> None:
    if not values:
        raise SpaceError(f'parameter {name}: no values')
    if len(set(values)) != len(values):
        raise SpaceError(f'parameter {name}: repeated values in {values}')
    for value in values:
        if not isinstance(value, str) or not value.strip() or value != value.strip() or any(
                bad in value for bad in _FORBIDDEN_TEXT):
            raise SpaceError(f'parameter {name}: bad value {value!r} (non-empty text without '
                             'surrounding spaces, \'"\' or line breaks)')


def _check_bounds(name: str, lower: Bound, upper: Bound, log: bool, integral: bool) -> None:
    constants = [b for b in (lower, upper) if not isinstance(b, Expression)]
    if any(isinstance(b, bool) or not isinstance(b, (int, float)) for b in constants):
        raise SpaceError(f'parameter {name}: bounds must be numbers or expressions')
    if integral and any(not float(b).is_integer() for b in constants):
        raise SpaceError(f'parameter {name}: integer bounds must be integers, got {constants}')
    if len(constants) == 2 and not lower < upper:  # type: ignore[operator]
        raise SpaceError(f'parameter {name}: lower bound {lower} must be below upper {upper}')
    if log and any(b <= 0 for b in constants):  # type: ignore[operator]
        raise SpaceError(f'parameter {name}: a log-scale domain must be > 0, got {constants}')


@dataclass(frozen=True)
class _Levels:
    """A choice among text values: the fields and checks `Categorical` and `Ordinal` share.

    Attributes:
        name: the parameter name. switch: the command-line label, prepended to the value.
        values: the levels, as text. condition: active only where this is TRUE (None: always).
    """

    name: str
    switch: str
    values: tuple[str, ...]
    condition: Expression | None = None

    def __post_init__(self) -> None:
        """Check name, switch and levels."""
        _check_name_and_switch(self.name, self.switch)
        _check_levels(self.name, self.values)


@dataclass(frozen=True)
class Categorical(_Levels):
    """An unordered choice among text values (irace type `c`); fields as `_Levels`."""


@dataclass(frozen=True)
class Ordinal(_Levels):
    """An ordered choice among text values (irace type `o`); sampled by index."""


@dataclass(frozen=True)
class _Range:
    """A number in [lower, upper]: the fields and checks `Integer` and `Real` share.

    Attributes:
        name: the parameter name. switch: the command-line label, prepended to the value.
        lower: the lower bound, a number or an expression over other parameters.
        upper: the upper bound, likewise. log: sampled on a log scale.
        condition: active only where this is TRUE (None: always).
    """

    integral: ClassVar[bool] = False
    """Whether the values (and constant bounds) are integers."""

    name: str
    switch: str
    lower: Bound
    upper: Bound
    log: bool = False
    condition: Expression | None = None

    def __post_init__(self) -> None:
        """Check name, switch and bounds."""
        _check_name_and_switch(self.name, self.switch)
        _check_bounds(self.name, self.lower, self.upper, self.log, self.integral)


@dataclass(frozen=True)
class Integer(_Range):
    """An integer in [lower, upper] (irace type `i`, `i,log`); bounds may be expressions."""

    integral: ClassVar[bool] = True


@dataclass(frozen=True)
class Real(_Range):
    """A real in [lower, upper] rounded to the space's digits (irace type `r`, `r,log`)."""


Parameter = Union[Categorical, Ordinal, Integer, Real]
Levelled = (Categorical, Ordinal)
Numerical = (Integer, Real)


def is_fixed(parameter: Parameter) -> bool:
    """Whether the parameter has one value (a fixed parameter does not count in d)."""
    return isinstance(parameter, Levelled) and len(parameter.values) == 1


def is_dependent(parameter: Parameter) -> bool:
    """Whether a bound of the parameter is an expression over other parameters."""
    return isinstance(parameter, Numerical) and any(
        isinstance(b, Expression) for b in (parameter.lower, parameter.upper))


def dependencies(parameter: Parameter) -> frozenset[str]:
    """Names the parameter's condition and bounds read."""
    names = parameter.condition.names if parameter.condition else frozenset()
    if isinstance(parameter, Numerical):
        for bound in (parameter.lower, parameter.upper):
            if isinstance(bound, Expression):
                names = names | bound.names
    return names


@dataclass(frozen=True)
class Configuration:
    """One point of a space: a value per parameter, None where inactive (irace's NA).

    Attributes:
        names: parameter names, in the space's order.
        values: text for categorical/ordinal, int for integer, float for real, None if inactive.
    """

    names: tuple[str, ...]
    values: tuple[Value, ...]

    def __getitem__(self, name: str) -> Value:
        """The value of parameter `name`."""
        return self.values[self.names.index(name)]

    def as_dict(self) -> dict[str, Value]:
        """The configuration as a fresh name -> value dict."""
        return dict(zip(self.names, self.values, strict=True))

    def __iter__(self) -> Iterator[tuple[str, Value]]:
        """Iterate over (name, value) pairs."""
        return iter(zip(self.names, self.values, strict=True))


def _topological_order(parameters: tuple[Parameter, ...]) -> tuple[int, ...]:
    """Indices with every parameter after those it depends on; ties keep file order."""
    index = {p.name: i for i, p in enumerate(parameters)}
    pending = {i: {index[n] for n in dependencies(p)} for i, p in enumerate(parameters)}
    order: list[int] = []
    while pending:
        ready = [i for i, needs in pending.items() if not needs - set(order)]
        if not ready:
            stuck = parameters[min(pending)].name
            raise SpaceError(f'parameter {stuck}: its condition or domain depends on itself '
                             '(a cycle of conditions)')
        order.append(min(ready))
        del pending[min(ready)]
    return tuple(order)


@dataclass(frozen=True)
class ParameterSpace:
    """The whole search space.

    Attributes:
        parameters: in file order.
        forbidden: a configuration for which any of these is TRUE is never sampled.
        digits: decimal places real values are rounded to (AutoMoDe: 2).
        order: parameter indices, parents before children (sampling order).

    Raises:
        SpaceError: naming the parameter at fault (duplicate name, unknown or non-numerical
            name in a condition or bound, a cycle), or the forbidden rule at fault.
    """

    parameters: tuple[Parameter, ...]
    forbidden: tuple[Expression, ...] = ()
    digits: int = DEFAULT_DIGITS
    order: tuple[int, ...] = field(init=False, compare=False, repr=False)
    _index: Mapping[str, int] = field(init=False, compare=False, repr=False)

    def __post_init__(self) -> None:
        """Check names and references; compute the sampling order."""
        object.__setattr__(self, 'parameters', tuple(self.parameters))
        object.__setattr__(self, 'forbidden', tuple(self.forbidden))
        index = {}
        for i, parameter in enumerate(self.parameters):
            if parameter.name in index:
                raise SpaceError(f'parameter {parameter.name}: defined twice')
            index[parameter.name] = i
        object.__setattr__(self, '_index', MappingProxyType(index))
        for parameter in self.parameters:
            self._check_references(parameter)
        for rule in self.forbidden:
            unknown = sorted(rule.names - set(index))
            if unknown:
                raise SpaceError(f'forbidden rule {rule.text!r}: unknown parameters {unknown}')
        if not isinstance(self.digits, int) or not 0 <= self.digits <= MAX_DIGITS:
            raise SpaceError(f'digits must be an integer in [0, {MAX_DIGITS}], got '
                             f'{self.digits!r}')
        object.__setattr__(self, 'order', _topological_order(self.parameters))

    def _check_references(self, parameter: Parameter) -> None:
        unknown = sorted(dependencies(parameter) - set(self._index))
        if unknown:
            raise SpaceError(f'parameter {parameter.name}: refers to unknown parameters {unknown}')
        if is_dependent(parameter):
            bound_names = dependencies(parameter) - (
                parameter.condition.names if parameter.condition else frozenset())
            bad = sorted(n for n in bound_names
                         if not isinstance(self.parameter(n), Numerical))
            if bad:
                raise SpaceError(f'parameter {parameter.name}: a domain may only depend on '
                                 f'integer or real parameters, not {bad}')

    @property
    def names(self) -> tuple[str, ...]:
        """Parameter names in file order."""
        return tuple(p.name for p in self.parameters)

    @property
    def num_variables(self) -> int:
        """The d of irace (`nbVariable`): the number of parameters that are not fixed."""
        return sum(not is_fixed(p) for p in self.parameters)

    def parameter(self, name: str) -> Parameter:
        """The parameter called `name`.

        Raises:
            SpaceError: if there is none.
        """
        if name not in self._index:
            raise SpaceError(f'unknown parameter {name!r}')
        return self.parameters[self._index[name]]

    def position(self, name: str) -> int:
        """Index of parameter `name` in `parameters`."""
        self.parameter(name)
        return self._index[name]

    def is_active(self, parameter: Parameter, values: Mapping[str, Value]) -> bool:
        """Whether `parameter`'s condition holds on the (partial) configuration `values`."""
        return parameter.condition is None or parameter.condition.is_true(values)

    def bounds(self, parameter: Integer | Real,
               values: Mapping[str, Value]) -> tuple[float, float]:
        """The domain [lower, upper] of a numerical parameter on the configuration `values`.

        Raises:
            ConfigurationError: if a bound is NA or the domain is empty there.
        """
        lower, upper = (_bound_value(b, values) for b in (parameter.lower, parameter.upper))
        if lower is None or upper is None or not lower <= upper:
            raise ConfigurationError(f'parameter {parameter.name}: domain [{lower}, {upper}] '
                                     'is empty or NA for this configuration')
        return lower, upper

    def is_forbidden(self, values: Mapping[str, Value]) -> bool:
        """Whether any forbidden rule is TRUE for the configuration `values`."""
        return any(rule.is_true(values) for rule in self.forbidden)

    def configuration(self, values: Mapping[str, Value]) -> Configuration:
        """Build and validate a configuration from a name -> value mapping.

        Raises:
            ConfigurationError: naming the parameter at fault.
        """
        unknown = sorted(set(values) - set(self._index))
        if unknown:
            raise ConfigurationError(f'unknown parameters {unknown}; allowed: {self.names}')
        config = Configuration(self.names, tuple(values.get(n) for n in self.names))
        self.validate(config)
        return config

    def validate(self, configuration: Configuration) -> None:
        """Check activity and domain of every value.

        Raises:
            ConfigurationError: naming the first parameter (in sampling order) at fault.
        """
        if configuration.names != self.names:
            raise ConfigurationError(f'configuration names {configuration.names} are not the '
                                     f"space's {self.names}")
        values = configuration.as_dict()
        for i in self.order:
            _check_value(self, self.parameters[i], values)
        if self.is_forbidden(values):
            raise ConfigurationError('configuration is forbidden by a forbidden rule')


def _bound_value(bound: Bound, values: Mapping[str, Value]) -> float | None:
    if not isinstance(bound, Expression):
        return float(bound)
    result = bound.evaluate(values)
    if result is None or isinstance(result, (str, tuple)):
        return None
    return float(result)


def _check_value(space: ParameterSpace, parameter: Parameter, values: Mapping[str, Value]) -> None:
    value, name = values[parameter.name], parameter.name
    if not space.is_active(parameter, values):
        if value is not None:
            raise ConfigurationError(f'parameter {name}: inactive but has value {value!r}')
        return
    if value is None:
        raise ConfigurationError(f'parameter {name}: active but has no value')
    if isinstance(parameter, Levelled):
        if value not in parameter.values:
            raise ConfigurationError(f'parameter {name}: {value!r} not in {parameter.values}')
        return
    integral = isinstance(parameter, Integer)
    if isinstance(value, bool) or not isinstance(value, int if integral else (int, float)):
        kind = 'an integer' if integral else 'a real'
        raise ConfigurationError(f'parameter {name}: {value!r} is not {kind}')
    lower, upper = space.bounds(parameter, values)
    if not lower <= value <= upper:
        raise ConfigurationError(f'parameter {name}: {value} outside [{lower}, {upper}]')
