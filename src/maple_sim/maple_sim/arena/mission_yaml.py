"""Strict reading of YAML mission documents: typed fields, each error naming file and field.

A user-written mission is user input, so nothing here may fail with a bare KeyError or
TypeError: every mistake becomes a `MissionError` that says which file, which field (as a
path such as `floor.regions[1].radius`) and what was expected.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import cast

from maple_controller.user_input import excerpt, InputError, load_yaml


class MissionError(ValueError):
    """A mission that cannot be loaded. The message names the file, the field and the fix.

    Attributes:
        source: the file (or other origin) of the mission.
        field: path of the offending field, e.g. `floor.regions[1].radius` ('' for the file).
        expected: what was expected, and what was found.
    """

    def __init__(self, source: str, field: str, expected: str) -> None:
        self.source = source
        self.field = field
        self.expected = expected
        where = f'{source}: {field}' if field else source
        super().__init__(f'{where}: {expected}')


def parse_yaml(text: str, source: str) -> object:
    """Return the document in `text`, or raise MissionError naming `source` and the line.

    Read as every user's YAML is (`user_input.load_yaml`): bounded depth and alias expansion,
    no key given twice.
    """
    try:
        return load_yaml(text, source)
    except InputError as error:
        line = '' if error.line is None else f'line {error.line}'
        raise MissionError(source, line, f'not valid YAML: {error.problem}') from None


@dataclass(frozen=True)
class Field:
    """One value of a mission document and where it came from.

    Attributes:
        value: the parsed YAML value.
        path: its field path inside the document ('' for the document itself).
        source: the file it was read from.
    """

    value: object
    path: str
    source: str

    def error(self, expected: str) -> MissionError:
        """Return the MissionError saying this field is not what was `expected`."""
        return MissionError(self.source, self.path or '(document)', expected)

    def child(self, key: str | int, value: object) -> Field:
        """Return the field at mapping key or sequence index `key` below this one."""
        if isinstance(key, int):
            return Field(value, f'{self.path}[{key}]', self.source)
        return Field(value, f'{self.path}.{key}' if self.path else key, self.source)

    def mapping(self, required: tuple[str, ...], optional: tuple[str, ...] = ()
                ) -> dict[str, Field]:
        """Return the entries of a mapping with exactly the required and some optional keys.

        Raises:
            MissionError: if the value is not a mapping, a key is unknown or one is missing.
        """
        if not isinstance(self.value, dict):
            found = _describe(self.value) if self.path else f'a {type(self.value).__name__}'
            raise self.error(f'expected a mapping with keys {list(required)}, got {found}')
        allowed = required + optional
        for key in self.value:
            if key not in allowed:
                raise self.child(str(key), None).error(
                    f'unknown key; allowed keys here are {list(allowed)}')
        for key in required:
            if key not in self.value:
                raise self.child(key, None).error('missing (required)')
        return {key: self.child(key, value) for key, value in self.value.items()}

    def sequence(self) -> list[Field]:
        """Return the items of a list, or raise MissionError."""
        if not isinstance(self.value, list):
            raise self.error(f'expected a list, got {_describe(self.value)}')
        return [self.child(index, item) for index, item in enumerate(self.value)]

    def number(self, minimum: float = -math.inf, strict: bool = False) -> float:
        """Return a finite number >= minimum (> minimum when `strict`), or raise MissionError."""
        value = self.value
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(f'expected a number, got {_describe(value)}')
        try:
            number = float(value)
        except OverflowError:  # an integer beyond float64
            number = math.inf
        if not math.isfinite(number):
            raise self.error(f'expected a finite number, got {_describe(value)}')
        if number < minimum or (strict and number == minimum):
            relation = '>' if strict else '>='
            raise self.error(f'expected a number {relation} {minimum:g}, got {number:g}')
        return number

    def integer(self, minimum: int, maximum: int) -> int:
        """Return an integer in [minimum, maximum], or raise MissionError naming the bounds."""
        if isinstance(self.value, bool) or not isinstance(self.value, int):
            raise self.error(f'expected an integer, got {_describe(self.value)}')
        if not minimum <= self.value <= maximum:
            raise self.error(f'expected an integer in {minimum}-{maximum}, '
                             f'got {_describe(self.value)}')
        return int(self.value)

    def bounded_number(self, maximum: float) -> float:
        """Return a finite number in (0, maximum], or raise MissionError naming the bound."""
        number = self.number(0.0, strict=True)
        if number > maximum:
            raise self.error(f'expected a number > 0 and at most {maximum:g}, '
                             f'got {_describe(self.value)}')
        return number

    def string(self) -> str:
        """Return a non-empty string, or raise MissionError."""
        if not isinstance(self.value, str) or not self.value.strip():
            raise self.error(f'expected a non-empty string, got {_describe(self.value)}')
        return self.value

    def choice(self, allowed: tuple[str, ...]) -> str:
        """Return a string that is one of `allowed`, or raise MissionError."""
        if self.value not in allowed:
            raise self.error(f'expected one of {list(allowed)}, got {_describe(self.value)}')
        return cast(str, self.value)

    def numbers(self, count: int) -> tuple[float, ...]:
        """Return a list of exactly `count` finite numbers, or raise MissionError."""
        items = self.sequence()
        if len(items) != count:
            raise self.error(f'expected a list of {count} numbers, got {len(items)} items')
        return tuple(item.number() for item in items)


def _describe(value: object) -> str:
    """Return a short description of a YAML value for an error message."""
    if isinstance(value, dict | list):
        return f'a {type(value).__name__}'
    if value is None:
        return 'nothing (null)'
    return excerpt(value)
