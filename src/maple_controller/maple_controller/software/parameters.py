"""Module settings shared by every architecture: parameter values checked against the catalogue."""

from __future__ import annotations

from collections.abc import Mapping
import math
import re

from maple_controller.modules.catalogue import (
    Behaviour,
    Condition,
    module_spec,
    Parameter,
    ParameterType,
)
from maple_controller.user_input import excerpt, MAX_NUMBER_LENGTH


class SoftwareError(ValueError):
    """Invalid control software or an invalid text form of it. The message names the place."""


class LocatedError(SoftwareError):
    """An error at a known place of a value.

    Attributes:
        path: the node, state, transition or field at fault, e.g. `root.children[2]` or
            `states[1].transitions[0].target`.
        problem: what is wrong there.
    """

    def __init__(self, path: str, problem: str) -> None:
        self.path, self.problem = path, problem
        super().__init__(f'{path}: {problem}')


ParameterValues = tuple[tuple[str, float], ...]
"""A module's parameter values as (AutoMoDe name, value) pairs in catalogue order."""

_INTEGER = re.compile(r'[+-]?[0-9]+')
_REAL = re.compile(r'[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?')


def describe_domain(parameter: Parameter) -> str:
    """Return the domain in words, e.g. 'an integer in 1-100' or 'a real in [1, 5]'."""
    low, high = canonical_number(parameter.low), canonical_number(parameter.high)
    if parameter.kind is ParameterType.INTEGER:
        return f'an integer in {low}-{high}'
    return f'a real in [{low}, {high}]'


def parameter_problem(parameter: Parameter, value: object) -> str | None:
    """Return what is wrong with `value` for `parameter`, or None when it is valid.

    Args:
        parameter: the catalogue parameter.
        value: a Python number (bools are rejected; integer parameters need an integral value).

    Returns:
        None, or a phrase such as 'expected an integer in 1-100, got 0'.
    """
    expected = f'expected {describe_domain(parameter)}, got {excerpt(value)}'
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return expected
    try:
        return None if parameter.contains(float(value)) else expected
    except OverflowError:  # an integer beyond float64
        return expected


def parameter_values(module: Behaviour | Condition,
                     values: Mapping[str, float] | ParameterValues) -> ParameterValues:
    """Check a module's parameter values and return them in catalogue order, as floats.

    Args:
        module: the behaviour or condition.
        values: every parameter of the module by AutoMoDe name (`rwm`, `att`, `rep`, `p`, `w`).

    Returns:
        The (name, value) pairs in the order of the module's `ModuleSpec`.

    Raises:
        SoftwareError: naming the module and the missing, unknown, repeated or out-of-domain
            parameter.
    """
    spec = module_spec(module)
    pairs = tuple(values.items()) if isinstance(values, Mapping) else tuple(values)
    given = dict(pairs)
    names = tuple(parameter.name for parameter in spec.parameters)
    if len(given) != len(pairs):
        raise SoftwareError(f'{spec.name}: a parameter is given twice')
    for name in given:
        if name not in names:
            allowed = ', '.join(names) or 'none'
            raise SoftwareError(f'{spec.name}: unknown parameter {name!r} (it has: {allowed})')
    result = []
    for parameter in spec.parameters:
        if parameter.name not in given:
            raise SoftwareError(
                f'{spec.name}: missing parameter {parameter.name} ({describe_domain(parameter)})')
        problem = parameter_problem(parameter, given[parameter.name])
        if problem:
            raise SoftwareError(f'{spec.name}: parameter {parameter.name}: {problem}')
        result.append((parameter.name, float(given[parameter.name])))
    return tuple(result)


def canonical_number(value: float) -> str:
    """Return the canonical text of a number: integral values without a fraction, else repr.

    `canonical_number(4.0) == '4'`, `canonical_number(0.57) == '0.57'`; the text parses back
    to the same float, so printing is exact.
    """
    value = float(value)
    if value.is_integer():
        return str(int(value))
    return repr(value)


def parse_number(text: str, integer: bool) -> float | None:
    """Return the number written in `text`, or None if it is not one.

    Args:
        text: decimal text (no `nan`, `inf`, underscores or spaces), at most
            `MAX_NUMBER_LENGTH` characters.
        integer: accept integer literals only.

    Returns:
        The value as a float, or None.
    """
    pattern = _INTEGER if integer else _REAL
    if len(text) > MAX_NUMBER_LENGTH or not pattern.fullmatch(text):
        return None
    try:
        value = float(int(text)) if integer else float(text)
    except OverflowError:
        return None
    return value if math.isfinite(value) else None
