"""Read and write irace's parameter file format (docs/reference-model.md, "The race").

One parameter a line: `<name> "<switch>" <type> (<domain>) [| <condition>]`, with `#` comments,
types `c`, `o`, `i`, `r`, `i,log` and `r,log`, and numerical bounds that are numbers or (quoted)
expressions over other parameters. An optional `[forbidden]` section holds one rule a line, and
an optional `[global]` section `digits = N` (the irace 4 spelling; in irace 3.5 digits is a
scenario option, which `digits` here stands for).
"""

from __future__ import annotations

from dataclasses import dataclass
import enum
import re

from maple_design.race.expressions import Expression, ExpressionError, format_number
from maple_design.race.parameter_space import (
    Categorical,
    DEFAULT_DIGITS,
    Integer,
    Ordinal,
    Parameter,
    ParameterSpace,
    Real,
    SpaceError,
)


class ParameterFileError(ValueError):
    """A malformed parameter file; names the file, the 1-based line and column."""

    def __init__(self, source: str, line: int, column: int, message: str) -> None:
        super().__init__(f'{source}:{line}:{column}: {message}')
        self.source, self.line, self.column, self.reason = source, line, column, message


@enum.unique
class ParameterType(enum.Enum):
    """The type field of a parameter line; the value is irace's spelling."""

    CATEGORICAL = 'c'
    ORDINAL = 'o'
    INTEGER = 'i'
    REAL = 'r'


@enum.unique
class Section(enum.Enum):
    """The sections of a parameter file."""

    PARAMETERS = ''
    FORBIDDEN = '[forbidden]'
    GLOBAL = '[global]'


MAX_PARAMETERS = 500
"""Most parameters a file may define (the largest shipped grammar, Chocolate's, has 133)."""
MAX_FORBIDDEN_RULES = 1000
"""Most `[forbidden]` rules (each is evaluated on every sampled configuration)."""

_NAME = re.compile(r'\s*([A-Za-z_.][A-Za-z0-9_.]*)')
_SWITCH = re.compile(r'\s*"([^"]*)"')
_TYPE = re.compile(r'\s*([a-z]+)(\s*,\s*log)?(?=[\s(])')
_NUMBER = re.compile(r'[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\Z')
_BARE_VALUE = re.compile(r'[A-Za-z0-9_.+\-]+\Z')
_DIGITS = re.compile(r'\s*digits\s*=\s*(\d+)\s*\Z')


@dataclass(frozen=True)
class _Line:
    """One line of the file being read, for error positions."""

    source: str
    number: int
    text: str

    def fail(self, column: int, message: str) -> ParameterFileError:
        return ParameterFileError(self.source, self.number, column, message)


def _strip_comment(text: str) -> str:
    quote = None
    for i, char in enumerate(text):
        if char in '"\'' and quote in (None, char):
            quote = None if quote else char
        elif char == '#' and quote is None:
            return text[:i]
    return text


def _split_items(line: _Line, start: int, end: int) -> list[tuple[str, int]]:
    """Split line.text[start:end] at top-level commas into (stripped item, column) pairs."""
    items, depth, quote, begin = [], 0, None, start
    for i in range(start, end + 1):
        char = line.text[i] if i < end else ','
        if char in '"\'' and quote in (None, char):
            quote = None if quote else char
        elif quote is None and char in '()':
            depth += 1 if char == '(' else -1
        elif quote is None and depth == 0 and char == ',':
            raw = line.text[begin:i]
            items.append((raw.strip(), begin + len(raw) - len(raw.lstrip()) + 1))
            begin = i + 1
    return items


def _domain_span(line: _Line, position: int) -> tuple[int, int]:
    """(start, end) of the text inside the domain's parentheses opening at/after position."""
    while position < len(line.text) and line.text[position].isspace():
        position += 1
    if position >= len(line.text) or line.text[position] != '(':
        raise line.fail(position + 1, 'expected a domain "(...)"')
    depth, quote = 0, None
    for i in range(position, len(line.text)):
        char = line.text[i]
        if char in '"\'' and quote in (None, char):
            quote = None if quote else char
        elif quote is None and char in '()':
            depth += 1 if char == '(' else -1
            if depth == 0:
                return position + 1, i
    raise line.fail(position + 1, 'unclosed "(" in the domain')


def _expression(line: _Line, text: str, column: int) -> Expression:
    try:
        return Expression.parse(text)
    except ExpressionError as error:
        raise line.fail(column + error.column - 1, error.reason) from None


def _bound(line: _Line, item: str, column: int, integral: bool) -> int | float | Expression:
    if not item:
        raise line.fail(column, 'empty bound')
    if item[0] in '"\'' and item[-1] == item[0] and len(item) > 1:
        return _expression(line, item[1:-1], column + 1)
    if _NUMBER.match(item):
        value = float(item)
        if integral and not value.is_integer():
            raise line.fail(column, f'integer bound {item} is not an integer')
        return int(value) if integral else value
    return _expression(line, item, column)


def _level(line: _Line, item: str, column: int) -> str:
    if len(item) > 1 and item[0] in '"\'' and item[-1] == item[0]:
        item = item[1:-1]
    if not item:
        raise line.fail(column, 'empty value')
    return item


def _scan(line: _Line, pattern: re.Pattern[str], position: int, what: str) -> re.Match[str]:
    match = pattern.match(line.text, position)
    if match is None:
        raise line.fail(position + 1 + len(line.text[position:]) - len(
            line.text[position:].lstrip()), f'expected {what}')
    return match


def _parse_type(line: _Line, position: int) -> tuple[ParameterType, bool, int]:
    match = _scan(line, _TYPE, position, 'a type (c, o, i, r, i,log or r,log)')
    column = match.start(1) + 1
    try:
        kind = ParameterType(match.group(1))
    except ValueError:
        raise line.fail(column, f'unknown type {match.group(1)!r}; allowed: c, o, i, r, '
                        'i,log, r,log') from None
    log = match.group(2) is not None
    if log and kind not in (ParameterType.INTEGER, ParameterType.REAL):
        raise line.fail(column, 'only i and r parameters can be on a log scale')
    return kind, log, match.end()


def _condition(line: _Line, position: int) -> Expression | None:
    rest = line.text[position:]
    if not rest.strip():
        return None
    column = position + len(rest) - len(rest.lstrip()) + 1
    if rest.strip()[0] != '|':
        raise line.fail(column, 'expected "| condition" or the end of the line')
    text = line.text[column:]
    return _expression(line, text, column + 1)


def _build(line: _Line, head: tuple[str, str, ParameterType, bool],
           items: list[tuple[str, int]], condition: Expression | None,
           column: int) -> Parameter:
    name, switch, kind, log = head
    if kind in (ParameterType.CATEGORICAL, ParameterType.ORDINAL):
        values = tuple(_level(line, text, col) for text, col in items)
        cls = Categorical if kind is ParameterType.CATEGORICAL else Ordinal
        return cls(name, switch, values, condition)
    if len(items) != 2:
        raise line.fail(column, f'a numerical domain has two bounds, found {len(items)}')
    integral = kind is ParameterType.INTEGER
    lower, upper = (_bound(line, text, col, integral) for text, col in items)
    cls = Integer if integral else Real
    return cls(name, switch, lower, upper, log, condition)


def _parse_parameter(line: _Line) -> Parameter:
    name = _scan(line, _NAME, 0, 'a parameter name')
    switch = _scan(line, _SWITCH, name.end(), 'a quoted switch, e.g. "--ants "')
    kind, log, position = _parse_type(line, switch.end())
    start, end = _domain_span(line, position)
    condition = _condition(line, end + 1)
    head = (name.group(1), switch.group(1), kind, log)
    try:
        return _build(line, head, _split_items(line, start, end), condition, start)
    except SpaceError as error:
        raise line.fail(name.start(1) + 1, str(error)) from None


def parse_parameters(text: str, source: str = '<text>',
                     digits: int = DEFAULT_DIGITS) -> ParameterSpace:
    """Parse the text of an irace parameter file.

    Args:
        text: the file's contents.
        source: the file name used in error messages.
        digits: decimal places of real parameters, unless a `[global]` section sets them.

    Returns:
        The space.

    Raises:
        ParameterFileError: naming source, line and column of the first fault, or of the
            parameter or rule beyond `MAX_PARAMETERS` or `MAX_FORBIDDEN_RULES`.
    """
    parameters, forbidden, section = [], [], Section.PARAMETERS
    for number, raw in enumerate(text.replace('\r\n', '\n').split('\n'), start=1):
        line = _Line(source, number, _strip_comment(raw).rstrip())
        stripped = line.text.strip()
        if not stripped:
            continue
        if stripped.lower() in {s.value for s in Section if s.value}:
            section = Section(stripped.lower())
        elif section is Section.PARAMETERS:
            if len(parameters) == MAX_PARAMETERS:
                raise line.fail(1, f'more than {MAX_PARAMETERS} parameters')
            parameters.append((line, _parse_parameter(line)))
        elif section is Section.FORBIDDEN:
            if len(forbidden) == MAX_FORBIDDEN_RULES:
                raise line.fail(1, f'more than {MAX_FORBIDDEN_RULES} forbidden rules')
            forbidden.append(_expression(line, line.text, 1))
        else:
            digits = _global_digits(line)
    return _space(source, parameters, forbidden, digits)


def _global_digits(line: _Line) -> int:
    match = _DIGITS.match(line.text)
    if match is None:
        raise line.fail(1, 'the [global] section allows only "digits = <integer>"')
    return int(match.group(1))


def _space(source: str, parameters: list[tuple[_Line, Parameter]],
           forbidden: list[Expression], digits: int) -> ParameterSpace:
    if not parameters:
        raise ParameterFileError(source, 1, 1, 'no parameters')
    try:
        return ParameterSpace(tuple(p for _, p in parameters), tuple(forbidden), digits)
    except SpaceError as error:
        line = next((ln for ln, p in parameters if f'parameter {p.name}' in str(error)),
                    parameters[0][0])
        raise line.fail(1, str(error)) from None


def _format_number(value: float, integral: bool) -> str:
    if integral or float(value).is_integer():
        return format_number(float(value))
    return repr(float(value))  # the shortest text that reads back to the same float


def _format_level(value: str) -> str:
    return value if _BARE_VALUE.match(value) else f'"{value}"'


def _format_domain(parameter: Parameter) -> str:
    if isinstance(parameter, (Categorical, Ordinal)):
        return ', '.join(_format_level(v) for v in parameter.values)
    integral = isinstance(parameter, Integer)
    return ', '.join(f'"{b.text}"' if isinstance(b, Expression) else _format_number(b, integral)
                     for b in (parameter.lower, parameter.upper))


def _type_field(parameter: Parameter) -> str:
    kinds = {Categorical: ParameterType.CATEGORICAL, Ordinal: ParameterType.ORDINAL,
             Integer: ParameterType.INTEGER, Real: ParameterType.REAL}
    log = getattr(parameter, 'log', False)
    return kinds[type(parameter)].value + (',log' if log else '')


def format_parameters(space: ParameterSpace, with_digits: bool = False) -> str:
    """Write a space in irace's parameter file format, columns aligned.

    Args:
        space: the space.
        with_digits: also write `[global] digits = N` (irace 4; irace 3.5 takes it as a
            scenario option instead).

    Returns:
        The file text, ending with a newline; `parse_parameters` reads it back equal.
    """
    rows = [(p.name, f'"{p.switch}"', _type_field(p), f'({_format_domain(p)})',
             f'| {p.condition.text}' if p.condition else '') for p in space.parameters]
    widths = [max(len(row[i]) for row in rows) for i in range(4)]
    lines = [' '.join(cell.ljust(w) for cell, w in zip(row, widths, strict=False)) + ' ' + row[4]
             for row in rows]
    text = '\n'.join(line.rstrip() for line in lines) + '\n'
    if space.forbidden:
        text += '\n[forbidden]\n' + ''.join(f'{rule.text}\n' for rule in space.forbidden)
    if with_digits:
        text += f'\n[global]\ndigits = {space.digits}\n'
    return text
