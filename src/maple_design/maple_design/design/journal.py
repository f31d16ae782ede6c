"""The SQLite journal of every evaluation of a design run: what makes a run resumable and exact.

A design run is deterministic given its configuration, so resuming is replaying: the race is
run again from the start and every evaluation the journal holds is answered from it, never
re-simulated. Rows are committed one batch at a time; a run killed at any moment loses at most
the batch in flight, which the resumed run computes again, identically.
"""

from __future__ import annotations

from dataclasses import astuple, dataclass, fields
from pathlib import Path
import sqlite3
from typing import Mapping, Sequence

SCHEMA_VERSION = '1'
SQLITE_MAGIC = b'SQLite format 3\x00'
"""The first 16 bytes of every SQLite database file."""


class JournalError(ValueError):
    """A journal that is corrupt, of another run, or inconsistent with this run. Names it."""


@dataclass(frozen=True)
class JournalEntry:
    """One evaluation: a candidate's control software played on one task.

    Attributes:
        candidate: the candidate's id in the run (an individual's number for EvoStick).
        task: the task's index in the run's task list.
        instance: the task's training instance.
        seed: the episode seed of the task.
        iteration: the iteration (or generation) that asked for it.
        software: the AutoMoDe string evaluated.
        score: the mission's score.
        wall_s: seconds the evaluation's batch took, per episode.
    """

    candidate: int
    task: int
    instance: int
    seed: int
    iteration: int
    software: str
    score: float
    wall_s: float


def _check_existing(path: Path) -> None:
    """Raise unless `path` is absent (a new journal) or a regular file holding a database."""
    if not path.exists() and not path.is_symlink():
        return
    if not path.is_file():
        raise JournalError(f'{path}: not a regular file; expected the SQLite journal')
    try:
        with path.open('rb') as stream:
            head = stream.read(len(SQLITE_MAGIC))
    except OSError as error:
        raise JournalError(f'{path}: cannot be read ({error.strerror})') from None
    if not head:
        raise JournalError(f'{path}: empty (0 bytes), not a journal; move it away to start '
                           'the run afresh')
    if head != SQLITE_MAGIC:
        raise JournalError(f'{path}: not an SQLite journal; move it away to start the run '
                           'afresh')


_COLUMNS = tuple(field.name for field in fields(JournalEntry))
_CREATE = (
    'CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)',
    'CREATE TABLE IF NOT EXISTS evaluations (row INTEGER PRIMARY KEY AUTOINCREMENT, '
    'candidate INTEGER NOT NULL, task INTEGER NOT NULL, instance INTEGER NOT NULL, '
    'seed INTEGER NOT NULL, iteration INTEGER NOT NULL, software TEXT NOT NULL, '
    'score REAL NOT NULL, wall_s REAL NOT NULL, UNIQUE (candidate, task))',
)


class Journal:
    """The evaluations of one run, in the order they were made."""

    def __init__(self, path: Path, identity: Mapping[str, str]) -> None:
        """Open or create the journal at `path` for the run described by `identity`.

        Raises:
            JournalError: if the file is not a journal (an empty file, or not SQLite: it is
                never silently started afresh), is corrupt, or belongs to another run (naming
                the first setting that differs).
        """
        self.path = Path(path)
        _check_existing(self.path)
        try:
            self._db = sqlite3.connect(self.path, isolation_level=None)
            self._db.execute('PRAGMA journal_mode=WAL')
            self._check_integrity()
            for statement in _CREATE:
                self._db.execute(statement)
            self._check_identity({'schema_version': SCHEMA_VERSION, **identity})
        except sqlite3.DatabaseError as error:
            raise JournalError(f'{self.path}: not a readable journal ({error})') from error

    def _check_integrity(self) -> None:
        status = self._db.execute('PRAGMA integrity_check').fetchone()[0]
        if status != 'ok':
            raise JournalError(f'{self.path}: the journal is corrupt ({status})')

    def _check_identity(self, identity: Mapping[str, str]) -> None:
        stored = dict(self._db.execute('SELECT key, value FROM meta').fetchall())
        if not stored:
            with self._db:
                self._db.execute('BEGIN')
                self._db.executemany('INSERT INTO meta VALUES (?, ?)', sorted(identity.items()))
            return
        for key, value in identity.items():
            if stored.get(key) != value:
                raise JournalError(f'{self.path}: the journal belongs to another run '
                                   f'({key} is {stored.get(key)!r} there, {value!r} here)')

    def lookup(self, candidate: int, task: int) -> JournalEntry | None:
        """Return the evaluation of `candidate` on `task`, if journaled."""
        row = self._db.execute(f'SELECT {", ".join(_COLUMNS)} FROM evaluations '
                               'WHERE candidate = ? AND task = ?', (candidate, task)).fetchone()
        return None if row is None else JournalEntry(*row)

    def record(self, entries: Sequence[JournalEntry]) -> None:
        """Append `entries` in one transaction (all or nothing)."""
        placeholders = ', '.join('?' for _ in _COLUMNS)
        with self._db:
            self._db.execute('BEGIN')
            self._db.executemany(
                f'INSERT INTO evaluations ({", ".join(_COLUMNS)}) VALUES ({placeholders})',
                [astuple(entry) for entry in entries])

    def entries(self) -> list[JournalEntry]:
        """Return every evaluation, in the order it was recorded."""
        rows = self._db.execute(f'SELECT {", ".join(_COLUMNS)} FROM evaluations ORDER BY row')
        return [JournalEntry(*row) for row in rows]

    def __len__(self) -> int:
        return int(self._db.execute('SELECT COUNT(*) FROM evaluations').fetchone()[0])

    def close(self) -> None:
        """Close the database."""
        self._db.close()
