"""An experiment's resumable journal: one JSON line per finished record (a frozen dataclass).

Shared by the experiments whose units take minutes (`irace_comparison`, `design_quality`):
each unit is appended as it ends, and a rerun reads the file back and skips the units it holds.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from dataclasses import asdict
import json
from pathlib import Path
from typing import Any, TypeVar

Record = TypeVar('Record')


def read_records(path: Path | None, record: Callable[..., Record],
                 key: Callable[[Record], Hashable], owner: str, what: str
                 ) -> dict[Hashable, Record]:
    """Return the records a journal holds, by key (none without one or before its first line).

    Raises:
        SystemExit: `owner` (the experiment), the file, the line and `what` it should have held.
    """
    if path is None or not path.exists():
        return {}
    records = {}
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        if not line.strip():
            continue
        try:
            entry = record(**json.loads(line))
        except (TypeError, ValueError) as error:
            raise SystemExit(f'{owner}: {path}:{number}: not {what}: {error}') from None
        records[key(entry)] = entry
    return records


def append_record(path: Path | None, record: Any) -> None:
    """Append a finished record (a dataclass) to the journal (nothing without one)."""
    if path is not None:
        with path.open('a') as journal:
            journal.write(json.dumps(asdict(record)) + '\n')
