"""A unit's record: written and read back unchanged, refused with the field named when bad."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st
import pytest

from maple_design.cli import study
from maple_design.design.journal import Journal, JournalEntry
from maple_design.studies.records import (
    Assessment,
    journal_digest,
    parse_record,
    read_records,
    record_document,
    RecordError,
    UnitRecord,
    write_record,
)
from maple_design.studies.units import UnitKey
from maple_design.studies.verification import differences, pick_units

names = st.text(st.characters(min_codepoint=32, max_codepoint=0x2FFF,
                               blacklist_categories=('Cs',)), min_size=1, max_size=20)
finite = st.floats(allow_nan=False, allow_infinity=False)


@st.composite
def records(draw) -> UnitRecord:
    key = UnitKey(draw(names), draw(names), draw(st.integers(1, 10**6)),
                  draw(st.integers(0, 2**31)))
    environments = draw(st.lists(names, max_size=3, unique=True))
    assessment = {}
    for environment in environments:
        scores = draw(st.lists(finite, max_size=8))
        assessment[environment] = Assessment(tuple(range(len(scores))), tuple(scores))
    return UnitRecord(key, draw(st.none() | st.integers(1, 1000)),
                      draw(st.dictionaries(names, names, max_size=4)), draw(names), draw(names),
                      draw(st.integers(0, 10**6)), draw(st.none() | finite), assessment,
                      draw(st.text('0123456789abcdef', min_size=64, max_size=64)),
                      draw(st.integers(0, 10**7)), draw(finite), draw(finite), draw(names))


SAMPLE_KEY = UnitKey('maple', 'aggregation', 5, 1)


def sample_record(key: UnitKey = SAMPLE_KEY) -> UnitRecord:
    return UnitRecord(key, None, {'method': key.method}, 'abc', '--bt-config', 5, 0.5,
                      {'simulation': Assessment((2**31,), (0.25,))}, '0' * 64, 6, 1.0, 2.0,
                      'machine')


@settings(max_examples=200, deadline=None)
@given(records())
def test_a_record_reads_back_as_written(record):
    text = json.dumps(record_document(record))
    assert parse_record(text, 'r.json') == record


def test_a_record_is_written_whole_under_its_units_name(tmp_path):
    record = sample_record()
    path = write_record(tmp_path, record)
    assert path.name == 'maple-aggregation-5-seed1.json'
    assert [p.name for p in tmp_path.iterdir()] == [path.name], 'no partial file is left'
    assert read_records(tmp_path, [record.key, UnitKey('x', 'y', 1, 1)]) == {record.key: record}


@pytest.mark.parametrize('change, message', [
    ({'version': 2}, 'record version 2'),
    ({'unit': {'method': 'maple'}}, "unit: field 'mission' is missing"),
    ({'runs_used': True}, "field 'runs_used' is True, not a number"),
    ({'best': 3}, "field 'best' has the wrong type"),
    ({'wall_s': 'fast'}, "field 'wall_s' has the wrong type"),
    ({'identity': {'method': 1}}, "'identity' must map names to strings"),
    ({'assessment': {'simulation': {'seeds': [1], 'scores': []}}}, 'as many as the scores'),
    ({'assessment': {'simulation': {'seeds': [1], 'scores': ['x']}}}, 'finite numbers'),
    ({'journal': []}, "field 'journal' has the wrong type"),
])
def test_a_bad_record_is_refused_naming_the_file_and_field(change, message):
    document = record_document(sample_record()) | change
    with pytest.raises(RecordError, match='^bad.json') as error:
        parse_record(json.dumps(document), 'bad.json')
    assert message in str(error.value)


def test_a_file_holding_another_units_record_is_named(tmp_path):
    write_record(tmp_path, sample_record())
    (tmp_path / 'maple-aggregation-5-seed1.json').rename(tmp_path / 'maple-foraging-5-seed1.json')
    with pytest.raises(RecordError, match='holds the record of maple-aggregation-5-seed1'):
        read_records(tmp_path, [UnitKey('maple', 'foraging', 5, 1)])


def test_a_corrupt_record_stops_the_status_with_one_line(capsys, tmp_path):
    (tmp_path / 'dummy-aggregation-100-seed1.json').write_text('{"version": 1')
    assert study.main(['3', '--scale', 'tiny', '--missions', 'aggregation', '--status',
                       '--records', str(tmp_path)]) == 2
    error = capsys.readouterr().err.strip()
    assert len(error.splitlines()) == 1 and 'dummy-aggregation-100-seed1.json' in error


def journal_of(path: Path, entries: list[JournalEntry]) -> Journal:
    journal = Journal(path, {'run': 'r'})
    journal.record(entries)
    return journal


def test_the_journal_digest_ignores_order_and_timing_but_not_scores(tmp_path):
    entries = [JournalEntry(c, t, 0, 10 * c + t, 0, 'sw', 0.5 * t, 0.1) for c in range(3)
               for t in range(2)]
    forward = journal_of(tmp_path / 'a.sqlite', entries)
    backward = journal_of(tmp_path / 'b.sqlite', [dataclasses.replace(e, wall_s=9.0)
                                                  for e in reversed(entries)])
    changed = journal_of(tmp_path / 'c.sqlite', [*entries[:-1],
                                                 dataclasses.replace(entries[-1], score=0.75)])
    digest = journal_digest({'simulation': forward})
    assert digest == journal_digest({'simulation': backward}) and digest[1] == 6
    assert digest != journal_digest({'simulation': changed})
    assert digest != journal_digest({'pseudo-reality': forward})


def test_verification_picks_spread_over_the_methods_and_repeat_with_the_seed():
    keys = [UnitKey(method, 'foraging', 5000, seed)
            for method in ('maple', 'chocolate', 'evostick') for seed in range(1, 6)]
    picked = pick_units(keys, 3, seed=1)
    assert sorted(key.method for key in picked) == ['chocolate', 'evostick', 'maple']
    assert picked == pick_units(reversed(keys), 3, seed=1)
    assert len(pick_units(keys, 100, seed=1)) == len(keys)


def test_a_re_run_differs_only_on_what_must_be_reproduced():
    record = sample_record()
    slower = dataclasses.replace(record, wall_s=99.0, cpu_s=99.0, machine='other', commit='d')
    assert differences(record, slower) == []
    other = dataclasses.replace(record, best='--fsm-config', journal_sha256='1' * 64)
    assert differences(record, other) == ['journal_sha256', 'best']
