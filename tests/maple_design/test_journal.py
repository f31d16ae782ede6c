"""The journal keeps every evaluation in order, refuses other runs' journals and corrupt files."""

from __future__ import annotations

import pytest

from maple_design.design.journal import Journal, JournalEntry, JournalError

IDENTITY = {'method': 'maple', 'mission': 'foraging', 'budget': '5000', 'seed': '1'}


def entry(candidate: int, task: int, score: float = 1.5) -> JournalEntry:
    return JournalEntry(candidate, task, 0, 1000 + task, 1, '--fsm-config --nstates 1 --s0 1',
                        score, 0.01)


def test_evaluations_come_back_in_order_and_by_key(tmp_path):
    journal = Journal(tmp_path / 'journal.sqlite', IDENTITY)
    journal.record([entry(1, 0), entry(2, 0, 3.0)])
    journal.record([entry(1, 1)])
    assert [(e.candidate, e.task) for e in journal.entries()] == [(1, 0), (2, 0), (1, 1)]
    assert journal.lookup(2, 0) == entry(2, 0, 3.0)
    assert journal.lookup(2, 1) is None
    assert len(journal) == 3


def test_a_reopened_journal_holds_what_was_committed(tmp_path):
    Journal(tmp_path / 'journal.sqlite', IDENTITY).record([entry(1, 0)])
    assert Journal(tmp_path / 'journal.sqlite', IDENTITY).entries() == [entry(1, 0)]


def test_an_evaluation_cannot_be_recorded_twice(tmp_path):
    journal = Journal(tmp_path / 'journal.sqlite', IDENTITY)
    journal.record([entry(1, 0)])
    with pytest.raises(Exception, match='UNIQUE'):
        journal.record([entry(3, 3), entry(1, 0)])
    assert len(journal) == 1, 'a failed batch leaves nothing behind'


def test_the_journal_of_another_run_is_refused_naming_the_difference(tmp_path):
    Journal(tmp_path / 'journal.sqlite', IDENTITY)
    with pytest.raises(JournalError, match="belongs to another run \\(seed is '1' there, '2'"):
        Journal(tmp_path / 'journal.sqlite', {**IDENTITY, 'seed': '2'})


def test_a_file_that_is_not_a_journal_is_refused(tmp_path):
    path = tmp_path / 'journal.sqlite'
    path.write_bytes(b'definitely not sqlite' * 100)
    with pytest.raises(JournalError, match='not an SQLite journal'):
        Journal(path, IDENTITY)


def test_a_damaged_database_is_refused(tmp_path):
    path = tmp_path / 'journal.sqlite'
    path.write_bytes(b'SQLite format 3\x00' + b'\xff' * 2000)
    with pytest.raises(JournalError, match='not a readable journal'):
        Journal(path, IDENTITY)


def test_an_empty_journal_file_is_refused_rather_than_started_afresh_issue_24(tmp_path):
    path = tmp_path / 'journal.sqlite'
    path.write_bytes(b'')
    with pytest.raises(JournalError, match=r'empty \(0 bytes\), not a journal'):
        Journal(path, IDENTITY)
    assert path.read_bytes() == b''
