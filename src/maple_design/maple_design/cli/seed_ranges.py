"""Seed lists as users write them on the command line: '1-100', '3', '1,5,9-12'."""

from __future__ import annotations

from maple_controller.randomness import MAX_SEED

MAX_SEEDS = 1_000_000


class SeedRangeError(ValueError):
    """A malformed seed list. Names the part at fault."""


def parse_seed_ranges(text: str) -> list[int]:
    """Return the seeds of `text`, in the order written, each once.

    Raises:
        SeedRangeError: on an empty part, a non-integer, a reversed range, a seed outside
            [0, 2**64 - 1], a repeated seed, or more than a million seeds.
    """
    seeds: list[int] = []
    for part in text.split(','):
        seeds += _part(part.strip(), text)
        if len(seeds) > MAX_SEEDS:
            raise SeedRangeError(f"seeds '{_cut(text)}': more than {MAX_SEEDS} seeds")
    if len(set(seeds)) != len(seeds):
        raise SeedRangeError(f"seeds '{_cut(text)}': a seed is given twice")
    return seeds


def _part(part: str, text: str) -> list[int]:
    low_text, dash, high_text = part.partition('-')
    try:
        low = int(low_text)
        high = int(high_text) if dash else low
    except ValueError:
        raise SeedRangeError(f"seeds '{_cut(text)}': '{_cut(part)}' is not a seed or a range "
                             'like 1-100') from None
    if not (0 <= low <= MAX_SEED and 0 <= high <= MAX_SEED):
        raise SeedRangeError(f"seeds '{_cut(text)}': '{_cut(part)}' is outside "
                             f'[0, {MAX_SEED}]')
    if high < low:
        raise SeedRangeError(f"seeds '{_cut(text)}': range '{_cut(part)}' goes down")
    if high - low >= MAX_SEEDS:
        raise SeedRangeError(f"seeds '{_cut(text)}': more than {MAX_SEEDS} seeds")
    return list(range(low, high + 1))


def _cut(text: str) -> str:
    """`text` cut to 40 characters for messages (a seed list can be as long as a shell allows)."""
    return text if len(text) <= 40 else f'{text[:40]}... ({len(text)} characters)'
