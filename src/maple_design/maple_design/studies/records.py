"""A finished unit's record: the small file a study's figures and tests are computed from.

A record is one JSON file per unit (<unit>.json), written once the unit's design and every
assessment are done, atomically, so a folder of records is always a set of whole units. It
holds what the report needs (the best and its assessment scores) and what proves where they
came from: the journal's identity, a digest of every journaled evaluation, the commit of the
sources, the machine and the CPU time. Records are small enough to commit; the journals they
digest stay in the work folder.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
import hashlib
import json
import math
import os
from pathlib import Path
import platform
import subprocess

from maple_controller.user_input import excerpt, InputError, load_json, read_text_file
from maple_design.design.journal import Journal
from maple_design.studies.units import UnitKey

RECORD_VERSION = 1
UNKNOWN_COMMIT = 'unknown'


class RecordError(ValueError):
    """A record that cannot be read, or is not a record; names the file and the field."""


@dataclass(frozen=True)
class Assessment:
    """A best's scores on fresh seeds in one environment, seed by seed."""

    seeds: tuple[int, ...]
    scores: tuple[float, ...]


@dataclass(frozen=True)
class UnitRecord:
    """What a finished unit produced (see the module docstring).

    Attributes:
        key: the unit.
        iterations: the race iterations it was designed with (None: irace's default).
        identity: the design journal's identity (method, mission digest, budget, seed, ...).
        commit: the git commit of the sources that computed it ('+dirty' if modified).
        best: the best control software, as its AutoMoDe string.
        runs_used: simulation runs the design used.
        training_score: the best's mean training score (None when the method has none).
        assessment: per environment, the best's scores on fresh seeds.
        journal_sha256: digest of every journaled evaluation (`journal_digest`).
        journal_rows: how many evaluations the digest covers.
        wall_s: seconds from the unit's start (this session's part) to its record.
        cpu_s: CPU seconds of its episodes and of its race.
        machine: where it ran (`this_machine`).
    """

    key: UnitKey
    iterations: int | None
    identity: Mapping[str, str]
    commit: str
    best: str
    runs_used: int
    training_score: float | None
    assessment: Mapping[str, Assessment]
    journal_sha256: str
    journal_rows: int
    wall_s: float
    cpu_s: float
    machine: str


def journal_digest(journals: Mapping[str, Journal]) -> tuple[str, int]:
    """Return the sha256 and row count of the evaluations of `journals` (environment: journal).

    Rows are taken in (environment, candidate, task) order and without their timings, so the
    digest depends only on what was evaluated and scored, not on the order or the speed.
    """
    digest, rows = hashlib.sha256(), 0
    for environment in sorted(journals):
        entries = sorted(journals[environment].entries(), key=lambda e: (e.candidate, e.task))
        for e in entries:
            digest.update(f'{environment}\t{e.candidate}\t{e.task}\t{e.instance}\t{e.seed}\t'
                          f'{e.iteration}\t{e.software}\t{e.score!r}\n'.encode())
        rows += len(entries)
    return digest.hexdigest(), rows


def record_path(folder: Path, key: UnitKey) -> Path:
    """Return the file of the record of `key` in `folder`."""
    return folder / f'{key.name}.json'


def record_document(record: UnitRecord) -> dict[str, object]:
    """Return the record as the JSON object its file holds."""
    return {
        'version': RECORD_VERSION,
        'unit': {'method': record.key.method, 'mission': record.key.mission,
                 'budget': record.key.budget, 'seed': record.key.seed},
        'iterations': record.iterations, 'identity': dict(record.identity),
        'commit': record.commit, 'best': record.best, 'runs_used': record.runs_used,
        'training_score': record.training_score,
        'assessment': {env: {'seeds': list(a.seeds), 'scores': list(a.scores)}
                       for env, a in record.assessment.items()},
        'journal': {'sha256': record.journal_sha256, 'rows': record.journal_rows},
        'wall_s': record.wall_s, 'cpu_s': record.cpu_s, 'machine': record.machine}


def write_record(folder: Path, record: UnitRecord) -> Path:
    """Write `record` into `folder` atomically (a reader sees the whole file or none)."""
    folder.mkdir(parents=True, exist_ok=True)
    path = record_path(folder, record.key)
    partial = path.with_name(f'.{path.name}.partial')
    partial.write_text(json.dumps(record_document(record), indent=1) + '\n')
    os.replace(partial, path)
    return path


def _field(data: Mapping[str, object], name: str, kind: type | tuple[type, ...],
           where: str) -> object:
    """Return data[name] if it is of `kind` (bool is no number), else raise naming it."""
    if name not in data:
        raise RecordError(f'{where}: field {name!r} is missing')
    value = data[name]
    if isinstance(value, bool) and bool not in (kind if isinstance(kind, tuple) else (kind,)):
        raise RecordError(f'{where}: field {name!r} is {excerpt(value)}, not a number')
    if not isinstance(value, kind):
        raise RecordError(f'{where}: field {name!r} has the wrong type ({excerpt(value)})')
    return value


def _number(data: Mapping[str, object], name: str, where: str) -> float:
    value = float(_field(data, name, (int, float), where))
    if not math.isfinite(value):
        raise RecordError(f'{where}: field {name!r} is not a finite number')
    return value


def _assessment(data: object, where: str) -> Assessment:
    if not isinstance(data, dict):
        raise RecordError(f'{where}: expected an object of seeds and scores')
    seeds, scores = _field(data, 'seeds', list, where), _field(data, 'scores', list, where)
    if len(seeds) != len(scores) or not all(
            isinstance(s, int) and not isinstance(s, bool) for s in seeds):
        raise RecordError(f'{where}: seeds must be integers, as many as the scores')
    if not all(isinstance(s, (int, float)) and not isinstance(s, bool) and math.isfinite(s)
               for s in scores):
        raise RecordError(f'{where}: scores must be finite numbers')
    return Assessment(tuple(seeds), tuple(float(s) for s in scores))


def parse_record(text: str, source: str) -> UnitRecord:
    """Return the record in `text` (the file `source`).

    Raises:
        RecordError: naming `source` and the field at fault.
    """
    try:
        data = load_json(text, source)
    except InputError as error:
        raise RecordError(str(error)) from None
    if not isinstance(data, dict):
        raise RecordError(f'{source}: not a unit record (expected a JSON object)')
    if _field(data, 'version', int, source) != RECORD_VERSION:
        raise RecordError(f'{source}: record version {excerpt(data["version"])}; this version '
                          f'reads {RECORD_VERSION}')
    unit = _field(data, 'unit', dict, source)
    key = UnitKey(_field(unit, 'method', str, f'{source}: unit'),
                  _field(unit, 'mission', str, f'{source}: unit'),
                  _field(unit, 'budget', int, f'{source}: unit'),
                  _field(unit, 'seed', int, f'{source}: unit'))
    identity = _field(data, 'identity', dict, source)
    if not all(isinstance(v, str) for v in identity.values()):
        raise RecordError(f"{source}: field 'identity' must map names to strings")
    iterations = _field(data, 'iterations', (int, type(None)), source)
    training = _field(data, 'training_score', (int, float, type(None)), source)
    journal = _field(data, 'journal', dict, source)
    assessment = _field(data, 'assessment', dict, source)
    return UnitRecord(
        key, iterations, identity, _field(data, 'commit', str, source),
        _field(data, 'best', str, source), _field(data, 'runs_used', int, source),
        None if training is None else _number(data, 'training_score', source),
        {env: _assessment(value, f'{source}: assessment {excerpt(env)}')
         for env, value in assessment.items()},
        _field(journal, 'sha256', str, f'{source}: journal'),
        _field(journal, 'rows', int, f'{source}: journal'),
        _number(data, 'wall_s', source), _number(data, 'cpu_s', source),
        _field(data, 'machine', str, source))


def read_record(path: Path) -> UnitRecord:
    """Return the record in the file `path`.

    Raises:
        RecordError: naming the file (and the field) if it is no readable record.
    """
    try:
        return parse_record(read_text_file(path), str(path))
    except InputError as error:
        raise RecordError(str(error)) from None


def read_records(folder: Path, keys: Iterable[UnitKey]) -> dict[UnitKey, UnitRecord]:
    """Return the records of `keys` found in `folder` (absent ones: not done yet).

    Raises:
        RecordError: if a record is unreadable or is another unit's.
    """
    if folder.exists() and not folder.is_dir():
        raise RecordError(f'{folder}: not a folder; expected the records folder')
    found = {}
    for key in keys:
        path = record_path(folder, key)
        if not path.exists():
            continue
        record = read_record(path)
        if record.key != key:
            raise RecordError(f'{path}: holds the record of {record.key.name}, not {key.name}')
        found[key] = record
    return found


def source_commit(folder: Path | None = None) -> str:
    """Return the git commit of the sources ('+dirty' if they differ from it), or 'unknown'."""
    here = folder or Path(__file__).resolve().parent
    try:
        commit = _git(here, 'rev-parse', 'HEAD')
        changed = _git(here, 'status', '--porcelain', '--untracked-files=no', '--', ':/src')
    except (OSError, subprocess.CalledProcessError):
        return UNKNOWN_COMMIT
    return commit + ('+dirty' if changed else '')


def _git(folder: Path, *arguments: str) -> str:
    return subprocess.run(['git', '-C', str(folder), *arguments], check=True, text=True,
                          capture_output=True, timeout=30).stdout.strip()


def this_machine() -> str:
    """Return what the machine is: processor, cores and Python, for a record's provenance."""
    return (f'{_processor()}, {os.cpu_count()} cores, {platform.system()} '
            f'{platform.release()}, Python {platform.python_version()}')


def _processor() -> str:
    """The processor's model name (Linux), else the architecture."""
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()

