"""Checks that recorded units come out the same on another commit or machine.

Records made over many sessions may span several commits. `--verify N` re-runs N recorded
units, picked at random but spread over the methods, from scratch on the current commit and
compares what must not change: the journal's digest (every evaluation and score), the best,
the assessment scores and the runs used. Each check is appended to verification.json beside
the records folder, and the report lists them, so a reader knows which commits' records were
shown to agree.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Sequence
from dataclasses import dataclass
import json
import os
from pathlib import Path
import random

from maple_controller.user_input import InputError, load_json, read_text_file
from maple_design.studies.records import RecordError, UnitRecord
from maple_design.studies.units import UnitKey

COMPARED = ('journal_sha256', 'best', 'assessment', 'runs_used')
"""What a re-run must reproduce; time, machine and commit may differ."""


class VerificationError(RuntimeError):
    """A re-run unit differs from its record; names the units and the fields."""


@dataclass(frozen=True)
class Check:
    """One --verify: the commit it ran on, the units it re-ran and those that differed."""

    commit: str
    units: tuple[str, ...]
    mismatched: tuple[str, ...]


def pick_units(keys: Iterable[UnitKey], count: int, seed: int) -> list[UnitKey]:
    """Return `count` of `keys` (all if fewer), shuffled by `seed`, the methods taken in turn."""
    by_method: dict[str, list[UnitKey]] = {}
    for key in sorted(keys):
        by_method.setdefault(key.method, []).append(key)
    shuffle = random.Random(seed)
    for keys_of_method in by_method.values():
        shuffle.shuffle(keys_of_method)
    methods = sorted(by_method)
    shuffle.shuffle(methods)
    picked: list[UnitKey] = []
    while len(picked) < count and any(by_method.values()):
        for method in methods:
            if by_method[method] and len(picked) < count:
                picked.append(by_method[method].pop())
    return picked


def differences(recorded: UnitRecord, rerun: UnitRecord) -> list[str]:
    """Return the compared fields on which `rerun` differs from `recorded`."""
    return [name for name in COMPARED if getattr(recorded, name) != getattr(rerun, name)]


def read_checks(path: Path) -> list[Check]:
    """Return the checks in `path` (none if absent).

    Raises:
        RecordError: naming the file if it is not a list of checks.
    """
    if not path.exists():
        return []
    try:
        data = load_json(read_text_file(path), str(path))
    except InputError as error:
        raise RecordError(str(error)) from None
    if not isinstance(data, list):
        raise RecordError(f'{path}: expected a list of checks')
    checks = []
    for index, item in enumerate(data):
        if not (isinstance(item, dict) and isinstance(item.get('commit'), str)
                and _names(item.get('units')) and _names(item.get('mismatched'))):
            raise RecordError(f'{path}: check {index} is not an object of commit, units and '
                              'mismatched (lists of unit names)')
        checks.append(Check(item['commit'], tuple(item['units']), tuple(item['mismatched'])))
    return checks


def _names(value: object) -> bool:
    return isinstance(value, list) and all(isinstance(name, str) for name in value)


def append_check(path: Path, check: Check) -> None:
    """Add `check` to the file `path`, atomically."""
    checks = [*read_checks(path), check]
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(f'.{path.name}.partial')
    partial.write_text(json.dumps([{'commit': c.commit, 'units': list(c.units),
                                    'mismatched': list(c.mismatched)} for c in checks],
                                  indent=1) + '\n')
    os.replace(partial, path)


def verification_lines(checks: Sequence[Check], units: Collection[str]) -> list[str]:
    """Return the report's lines on the checks that re-ran some of `units`."""
    relevant = [(check, [name for name in check.units if name in units]) for check in checks]
    relevant = [(check, names) for check, names in relevant if names]
    if not relevant:
        return ['No record of this study has been re-run on another commit yet '
                '(`study K --verify N`).']
    lines = ['| commit | units re-run | differing |', '|---|---|---|']
    for check, names in relevant:
        differing = [name for name in check.mismatched if name in names]
        lines.append(f'| `{check.commit[:12]}` | {len(names)} | '
                     f'{", ".join(differing) if differing else "none"} |')
    return lines
