"""Seed lists on the command line parse strictly and round-trip."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st
import pytest

from maple_design.cli.seed_ranges import parse_seed_ranges, SeedRangeError


def format_seed_ranges(seeds):
    """The shortest text of `seeds` in parts 'a' and 'a-b', in order."""
    parts, start = [], 0
    for end in range(1, len(seeds) + 1):
        if end == len(seeds) or seeds[end] != seeds[end - 1] + 1:
            first, last = seeds[start], seeds[end - 1]
            parts.append(str(first) if first == last else f'{first}-{last}')
            start = end
    return ','.join(parts)


def test_ranges_and_single_seeds_combine_in_order():
    assert parse_seed_ranges('5,1-3, 9') == [5, 1, 2, 3, 9]


@given(st.lists(st.integers(0, 10**6), unique=True, max_size=40))
def test_formatting_round_trips(seeds):
    if seeds:
        assert parse_seed_ranges(format_seed_ranges(seeds)) == seeds


@pytest.mark.parametrize('text, message', [
    ('', "'' is not a seed"),
    ('1-', "'1-' is not a seed"),
    ('a-3', "'a-3' is not a seed"),
    ('5-2', "range '5-2' goes down"),
    ('-1', "'-1' is not a seed"),
    ('1-3,2', 'a seed is given twice'),
    ('18446744073709551616', 'is outside'),
    ('0-2000000', 'more than 1000000 seeds'),
])
def test_malformed_seed_lists_are_rejected_naming_the_part(text, message):
    with pytest.raises(SeedRangeError, match=message):
        parse_seed_ranges(text)
