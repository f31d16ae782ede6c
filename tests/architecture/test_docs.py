"""The README is for users, and measured figures live in docs/benchmarks.md (STYLE.md rule 12)."""

from __future__ import annotations

import re

import pytest

from support.repository import ROOT

README = ROOT / 'README.md'
BENCHMARKS = ROOT / 'docs' / 'benchmarks.md'
README_MAX_LINES = 150

DATE = re.compile(r'\b20\d\d-\d\d-\d\d\b')
MEASUREMENT = re.compile(
    r'\b\d+(?:[.,]\d+)?\s?(?:µs|us|ms|s|min|minutes?|seconds?|h|hours?)\b'  # a duration
    r'|\b\d+(?:\.\d+)?\s?(?:episodes|runs|evaluations|steps)/s\b'  # a rate
    r'|\b\d+(?:\.\d+)?\s?(?:×|x\b)'  # a ratio
    r'|\b\d+(?:\.\d+)?\s?%'  # a share
)
"""A measured figure as prose writes it: `6.92 min`, `15.62 episodes/s`, `21.2×`, `76.7 %`."""
COMMAND = re.compile(r'`[^`]+`')
MACHINE = re.compile(r'\b\d+-core\b')


def dated_measurements(text: str) -> list[str]:
    """Return the lines of `text` holding a date or a measured figure."""
    return [line for line in text.splitlines() if DATE.search(line) or MEASUREMENT.search(line)]


def table_rows(text: str) -> list[list[str]]:
    """Return the cells of every row of the markdown tables in `text`, header rows included."""
    rows = []
    for line in text.splitlines():
        if line.startswith('|') and not re.fullmatch(r'\|(\s*:?-+:?\s*\|)+', line.strip()):
            rows.append([cell.strip() for cell in line.strip().strip('|').split(' | ')])
    return rows


def test_the_readme_is_at_most_150_lines():
    lines = README.read_text().splitlines()
    assert len(lines) <= README_MAX_LINES, (
        f'README.md has {len(lines)} lines; figures go to docs/benchmarks.md, reference to docs/')


def test_the_readme_holds_no_date_and_no_measured_figure():
    found = dated_measurements(README.read_text())
    assert not found, f'move these to docs/benchmarks.md (latest value only): {found}'


@pytest.mark.parametrize('line', [
    '*On the machine of 2026-12-22*, the same command took',
    'the 5000-run design took **6.92 minutes** with the new defaults',
    'Bare episodes ran at 15.62 episodes/s in batches of 64',
    'the share of bare throughput fell to **76.7 %**',
    'median 21.2×; 1.67 to 1.91 µs against 33.9 to 39.9 µs',
    '1 571 tests took 10 min 42 s on a fresh clone',
])
def test_a_dated_measurement_is_recognised(line):
    assert dated_measurements(line) == [line]


@pytest.mark.parametrize('line', [
    'ros2_ws/enter ros2 run maple_design race --method maple --mission foraging --budget 1000',
    'design Maple control software for foraging (1000 simulation runs, 2 processes)',
    'Robot namespaces are `/epuck_00` … `/epuck_19`; the twelve modules and two module profiles',
    'builds the four packages with colcon into `ros2_ws/install`; x86-64 CPUs with AVX2',
])
def test_ordinary_prose_is_not_taken_for_a_measurement(line):
    assert dated_measurements(line) == []


def test_the_readme_links_only_docs_that_exist():
    links = re.findall(r'\]\(([^)#]+)\)', README.read_text())
    missing = [link for link in links
               if not link.startswith('http') and not (ROOT / link).exists()]
    assert not missing


def test_benchmarks_hold_one_table_of_figure_value_command_machine_date():
    rows = table_rows(BENCHMARKS.read_text())
    headers = [row for row in rows if row[-1] == 'date']
    assert headers == [['figure', 'value', 'command', 'machine', 'date']]
    assert len(rows) > 1


def test_every_benchmark_row_has_a_command_a_machine_and_a_date():
    header, *rows = table_rows(BENCHMARKS.read_text())
    incomplete = [row[0] for row in rows
                  if len(row) != len(header) or not COMMAND.search(row[2])
                  or not MACHINE.search(row[3]) or not DATE.match(row[4])]
    assert not incomplete, f'rows without a command, a machine or a date: {incomplete}'


def test_every_benchmark_figure_appears_once_with_its_latest_value_only():
    _, *rows = table_rows(BENCHMARKS.read_text())
    figures = [row[0] for row in rows]
    assert len(figures) == len(set(figures)), 'one row per figure: keep the latest measurement'
