"""A small, safe expression language for irace conditions, forbidden rules and dependent bounds.

irace writes these as R expressions. We parse the subset that parameter
files use and evaluate it with R's semantics for missing values: an inactive parameter is NA
(`None`), comparisons and arithmetic with NA give NA, and `&`/`|` are three-valued. User text is
never passed to Python's `eval`.

Grammar, loosest binding first (R's precedence order)::

    or      := and (('|' | '||') and)*
    and     := not (('&' | '&&') not)*
    not     := '!' not | compare
    compare := sum (('==' | '!=' | '<' | '<=' | '>' | '>=') sum)?
    sum     := product (('+' | '-') product)*
    product := special (('*' | '/') special)*
    special := unary ('%in%' unary)*
    unary   := '-' unary | '+' unary | atom
    atom    := NUMBER | STRING | TRUE | FALSE | NA | NAME | NAME '(' args ')' | '(' or ')'

An expression holds at most `MAX_TOKENS` tokens nested at most `MAX_DEPTH` levels (parentheses,
calls and unary operators), checked while parsing, so that neither the parser nor the evaluator
of a hostile file can run out of stack.

Categorical and ordinal values are strings, so as in R a comparison of a string with a number
compares the number's text (`S0 == 0` is `S0 == "0"`; `a > 10` is lexicographic).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
import enum
import math
import operator
import re
from types import MappingProxyType
from typing import Union

Scalar = Union[bool, int, float, str, None]
Value = Union[Scalar, tuple[Scalar, ...]]

KEYWORDS = MappingProxyType({'TRUE': True, 'FALSE': False, 'NA': None, 'T': True, 'F': False})
_TOKEN = re.compile(
    r'(?P<space>\s+)'
    r'|(?P<number>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)'
    r'|(?P<string>"[^"]*"|\'[^\']*\')'
    r'|(?P<name>[A-Za-z_.][A-Za-z0-9_.]*)'
    r'|(?P<op>%in%|==|!=|<=|>=|&&|\|\||[<>!&|+\-*/(),])')
MAX_TOKENS = 256
"""Most tokens in one expression (a parameter file's longest is a few dozen)."""
MAX_DEPTH = 32
"""Deepest nesting of parentheses, calls and unary operators in one expression."""
MAX_NUMBER_LENGTH = 40
"""Longest numeral (a float64 needs at most 24 characters)."""


class ExpressionError(ValueError):
    """A malformed expression; `column` is the 1-based column of the fault in the text."""

    def __init__(self, message: str, column: int) -> None:
        super().__init__(f'column {column}: {message}')
        self.reason = message
        self.column = column


@enum.unique
class TokenKind(enum.Enum):
    """Lexical classes of the expression language."""

    NUMBER = 'number'
    STRING = 'string'
    NAME = 'name'
    OP = 'op'
    END = 'end'


@dataclass(frozen=True)
class Token:
    """One token and its 1-based column."""

    kind: TokenKind
    text: str
    column: int


@dataclass(frozen=True)
class Literal:
    """A constant: number, string, logical or NA."""

    value: Scalar


@dataclass(frozen=True)
class Name:
    """A reference to another parameter's value."""

    name: str


@dataclass(frozen=True)
class Unary:
    """`!x`, `-x` or `+x`."""

    op: str
    operand: Node


@dataclass(frozen=True)
class Binary:
    """An infix operation."""

    op: str
    left: Node
    right: Node


@dataclass(frozen=True)
class Call:
    """A call of one of the allowed functions (`FUNCTIONS`)."""

    function: str
    args: tuple[Node, ...]


Node = Union[Literal, Name, Unary, Binary, Call]


def tokenize(text: str) -> tuple[Token, ...]:
    """Split `text` into tokens.

    Raises:
        ExpressionError: at the first character that starts no token.
    """
    tokens, position = [], 0
    while position < len(text):
        match = _TOKEN.match(text, position)
        if match is None:
            raise ExpressionError(f'unexpected character {text[position]!r}', position + 1)
        kind = match.lastgroup
        if kind == 'number' and len(match.group()) > MAX_NUMBER_LENGTH:
            raise ExpressionError(f'a number of more than {MAX_NUMBER_LENGTH} characters',
                                  position + 1)
        if kind != 'space':
            tokens.append(Token(TokenKind(kind), match.group(), position + 1))
        if len(tokens) > MAX_TOKENS:
            raise ExpressionError(f'more than {MAX_TOKENS} tokens in one expression',
                                  position + 1)
        position = match.end()
    tokens.append(Token(TokenKind.END, '', len(text) + 1))
    return tuple(tokens)


@dataclass
class _Parser:
    """Recursive-descent parser over a token tuple (local to one `parse` call)."""

    tokens: tuple[Token, ...]
    position: int = 0
    depth: int = 0

    def nested(self, parse: Callable[[], Node]) -> Node:
        """Parse one level deeper with `parse`, refusing nesting beyond MAX_DEPTH."""
        if self.depth >= MAX_DEPTH:
            raise ExpressionError(f'nested deeper than {MAX_DEPTH} levels', self.peek().column)
        self.depth += 1
        try:
            return parse()
        finally:
            self.depth -= 1

    def peek(self) -> Token:
        return self.tokens[self.position]

    def take(self, *ops: str) -> Token | None:
        token = self.peek()
        if token.kind is TokenKind.OP and token.text in ops:
            self.position += 1
            return token
        return None

    def expect(self, op: str) -> None:
        if self.take(op) is None:
            token = self.peek()
            raise ExpressionError(f'expected {op!r}, found {token.text or "end"!r}', token.column)

    def binary_level(self, ops: tuple[str, ...], operand: Callable[[], Node],
                     chain: bool = True) -> Node:
        left = operand()
        while (token := self.take(*ops)) is not None:
            left = Binary(_CANONICAL.get(token.text, token.text), left, operand())
            if not chain:
                break
        return left

    def disjunction(self) -> Node:
        return self.binary_level(('|', '||'), self.conjunction)

    def conjunction(self) -> Node:
        return self.binary_level(('&', '&&'), self.negation)

    def negation(self) -> Node:
        if self.take('!') is not None:
            return Unary('!', self.nested(self.negation))
        return self.comparison()

    def comparison(self) -> Node:
        return self.binary_level(('==', '!=', '<', '<=', '>', '>='), self.sum, chain=False)

    def sum(self) -> Node:
        return self.binary_level(('+', '-'), self.product)

    def product(self) -> Node:
        return self.binary_level(('*', '/'), self.special)

    def special(self) -> Node:
        return self.binary_level(('%in%',), self.unary)

    def unary(self) -> Node:
        token = self.take('-', '+')
        if token is not None:
            return Unary(token.text, self.nested(self.unary))
        return self.atom()

    def atom(self) -> Node:
        token = self.peek()
        self.position += 1
        if token.kind is TokenKind.NUMBER:
            return Literal(_number(token.text))
        if token.kind is TokenKind.STRING:
            return Literal(token.text[1:-1])
        if token.kind is TokenKind.NAME:
            return self.name_or_call(token)
        if token.kind is TokenKind.OP and token.text == '(':
            inner = self.nested(self.disjunction)
            self.expect(')')
            return inner
        raise ExpressionError(f'unexpected {token.text or "end of expression"!r}', token.column)

    def name_or_call(self, token: Token) -> Node:
        if token.text in KEYWORDS:
            return Literal(KEYWORDS[token.text])
        if self.take('(') is None:
            return Name(token.text)
        if token.text not in FUNCTIONS:
            raise ExpressionError(
                f'unknown function {token.text!r}; allowed: {", ".join(FUNCTIONS)}', token.column)
        args: list[Node] = []
        if self.take(')') is None:
            args.append(self.nested(self.disjunction))
            while self.take(',') is not None:
                args.append(self.nested(self.disjunction))
            self.expect(')')
        return Call(token.text, tuple(args))


_CANONICAL = MappingProxyType({'&&': '&', '||': '|'})


def _number(text: str) -> int | float:
    value = float(text)
    return int(value) if value.is_integer() and abs(value) < 2**53 else value


def _names(node: Node) -> frozenset[str]:
    if isinstance(node, Name):
        return frozenset((node.name,))
    if isinstance(node, Unary):
        return _names(node.operand)
    if isinstance(node, Binary):
        return _names(node.left) | _names(node.right)
    if isinstance(node, Call):
        return frozenset().union(*(_names(arg) for arg in node.args))
    return frozenset()


@dataclass(frozen=True)
class Expression:
    """A parsed expression; equal when the source texts are equal.

    Attributes:
        text: the source text, kept for writing parameter files back.
        tree: the syntax tree.
        names: every parameter name the expression reads.
    """

    text: str
    tree: Node = field(compare=False, repr=False)
    names: frozenset[str] = field(compare=False, repr=False)

    @classmethod
    def parse(cls, text: str) -> Expression:
        """Parse `text`.

        Raises:
            ExpressionError: naming the column of the first fault.
        """
        parser = _Parser(tokenize(text))
        tree = parser.disjunction()
        token = parser.peek()
        if token.kind is not TokenKind.END:
            raise ExpressionError(f'unexpected {token.text!r} after the expression', token.column)
        return cls(text.strip(), tree, _names(tree))

    def evaluate(self, values: Mapping[str, Scalar]) -> Value:
        """Evaluate with R semantics; `values` maps parameter names to values (None = NA).

        Raises:
            KeyError: if the expression reads a name absent from `values`.
        """
        return evaluate(self.tree, values)

    def is_true(self, values: Mapping[str, Scalar]) -> bool:
        """Whether the expression is TRUE (NA and FALSE are both not TRUE, as in irace)."""
        result = self.evaluate(values)
        if isinstance(result, tuple) or result is None or isinstance(result, str):
            return False
        return bool(result)


def format_number(value: float) -> str:
    """Text of a number as R's `as.character` gives it (15 significant digits, no `.0`)."""
    if isinstance(value, bool):
        return 'TRUE' if value else 'FALSE'
    if float(value).is_integer() and abs(value) < 1e15:
        return str(int(value))
    return f'{value:.15g}'


def _as_text(value: Scalar) -> str:
    return value if isinstance(value, str) else format_number(value)  # type: ignore[arg-type]


def _compare(op: Callable[[object, object], bool], left: Scalar, right: Scalar) -> Scalar:
    if left is None or right is None:
        return None
    if isinstance(left, str) or isinstance(right, str):
        return op(_as_text(left), _as_text(right))
    return op(float(left), float(right))


def _arithmetic(op: Callable[[float, float], float], left: Scalar, right: Scalar) -> Scalar:
    if left is None or right is None:
        return None
    if isinstance(left, str) or isinstance(right, str):
        raise TypeError('non-numeric argument to binary operator')
    return op(float(left), float(right))


def _divide(left: float, right: float) -> float:
    if right == 0.0:
        return math.nan if left == 0.0 else math.copysign(math.inf, left)
    return left / right


def _and(left: Scalar, right: Scalar) -> Scalar:
    if left is False or right is False:
        return False
    if left is None or right is None:
        return None
    return bool(left) and bool(right)


def _or(left: Scalar, right: Scalar) -> Scalar:
    if left is True or right is True:
        return True
    if left is None or right is None:
        return None
    return bool(left) or bool(right)


def _member(left: Value, right: Value) -> bool:
    pool = right if isinstance(right, tuple) else (right,)
    if left is None:
        return None in pool
    text = any(isinstance(v, str) for v in pool) or isinstance(left, str)
    key = _as_text if text else (lambda v: v if v is None else float(v))
    return key(left) in {key(v) for v in pool}  # type: ignore[arg-type]


def _logical(value: Scalar) -> Scalar:
    return None if value is None else bool(value)


_BINARY = MappingProxyType({
    '==': lambda a, b: _compare(operator.eq, a, b),
    '!=': lambda a, b: _compare(operator.ne, a, b),
    '<': lambda a, b: _compare(operator.lt, a, b),
    '<=': lambda a, b: _compare(operator.le, a, b),
    '>': lambda a, b: _compare(operator.gt, a, b),
    '>=': lambda a, b: _compare(operator.ge, a, b),
    '+': lambda a, b: _arithmetic(operator.add, a, b),
    '-': lambda a, b: _arithmetic(operator.sub, a, b),
    '*': lambda a, b: _arithmetic(operator.mul, a, b),
    '/': lambda a, b: _arithmetic(_divide, a, b),
    '&': lambda a, b: _and(_logical(a), _logical(b)),
    '|': lambda a, b: _or(_logical(a), _logical(b)),
})


def _extreme(pick: Callable[..., float], *args: Value) -> Scalar:
    flat = [v for arg in args for v in (arg if isinstance(arg, tuple) else (arg,))]
    if any(v is None for v in flat):
        return None
    return pick(float(v) for v in flat)  # type: ignore[arg-type]


FUNCTIONS = MappingProxyType({
    'c': lambda *args: tuple(v for a in args for v in (a if isinstance(a, tuple) else (a,))),
    'max': lambda *args: _extreme(max, *args),
    'min': lambda *args: _extreme(min, *args),
    'abs': lambda x: None if x is None else abs(float(x)),
    'is.na': lambda x: x is None,
})


def _unary(op: str, value: Value) -> Value:
    if isinstance(value, tuple):
        raise TypeError(f'operator {op!r} applied to a vector')
    if value is None:
        return None
    if op == '!':
        return not bool(value)
    if isinstance(value, str):
        raise TypeError(f'invalid argument to unary operator {op!r}')
    return -float(value) if op == '-' else float(value)


def evaluate(node: Node, values: Mapping[str, Scalar]) -> Value:
    """Evaluate a syntax tree with R's NA semantics (see the module docstring).

    Raises:
        KeyError: if a name is absent from `values`.
        TypeError: on arithmetic with strings or a vector where a scalar is needed.
    """
    if isinstance(node, Literal):
        return node.value
    if isinstance(node, Name):
        return values[node.name]
    if isinstance(node, Unary):
        return _unary(node.op, evaluate(node.operand, values))
    if isinstance(node, Call):
        return FUNCTIONS[node.function](*(evaluate(arg, values) for arg in node.args))
    left, right = evaluate(node.left, values), evaluate(node.right, values)
    if node.op == '%in%':
        return _member(left, right)
    if isinstance(left, tuple) or isinstance(right, tuple):
        raise TypeError(f'operator {node.op!r} applied to a vector; use %in%')
    return _BINARY[node.op](left, right)
