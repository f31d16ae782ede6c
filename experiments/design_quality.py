"""Design quality of two design cells on one mission, medians over designs (issue 6, Study 2).

Run: `ros2_ws/enter python experiments/design_quality.py --mission aggregation
--cells maple:1000 chocolate:1350 [--seeds 1-10] [--jobs 2] [--post-eval 50]
[--journal FILE.jsonl] [--out FILE.md]`.

A cell is a method and a budget. Each design of a cell is the design run `race` makes (same
race, same sub-steps, same lookahead), with design seed k. Every best is post-evaluated on the
same fresh seeds at the reference's sub-steps (common random numbers, as `race --post-eval`), and
its quality is the mean score. The table gives each cell's median and quartiles over its designs
and a one-sided Wilcoxon rank-sum test of "the first cell designs better than the second"
(and the reverse test).

Designs run seed by seed, alternating the cells, so a stopped comparison is balanced. With
`--journal`, every finished design is appended to the file (one JSON line) and a design the file
already holds is not run again: an interrupted comparison resumes where it stopped.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
import sys

from irace_comparison import MissionProblem, SIGNIFICANCE
from jsonl_journal import append_record, read_records
import numpy as np
from scipy.stats import ranksums

from maple_design.backends.local import LocalBackend
from maple_design.cli.seed_ranges import parse_seed_ranges
from maple_design.design.design_run import check_design_budget
from maple_design.episodes.missions import cached_mission
from maple_design.methods.methods import method_by_name


@dataclass(frozen=True)
class Cell:
    """A design method at a budget."""

    method: str
    budget: int

    def __str__(self) -> str:
        return f'{self.method} at {self.budget}'


@dataclass(frozen=True)
class Design:
    """One finished design: its best and the best's quality (a journal line)."""

    mission: str
    method: str
    budget: int
    seed: int
    post_eval: int
    quality: float
    best: str
    seconds: float

    @property
    def key(self) -> tuple[str, str, int, int, int]:
        """What identifies the design in a journal (its quality depends on the post-eval count)."""
        return self.mission, self.method, self.budget, self.seed, self.post_eval


def parse_cell(text: str, mission: str) -> Cell:
    """Return the cell `method:budget`, checked against the method's minimum budget.

    Raises:
        SystemExit: naming the cell and what is wrong with it.
    """
    method, _, budget = text.partition(':')
    if not budget.isdigit():
        raise SystemExit(f'design_quality: cell {text!r}: expected METHOD:BUDGET, '
                         'e.g. maple:1000')
    try:
        check_design_budget(method_by_name(method, cached_mission(mission).objective.name),
                            int(budget))
    except ValueError as error:  # BudgetError, MethodError, MissionError
        raise SystemExit(f'design_quality: cell {text!r}: {error}') from None
    return Cell(method, int(budget))


def read_journal(path: Path | None) -> dict[tuple[str, str, int, int, int], Design]:
    """Return the designs a journal holds (none without one)."""
    return read_records(path, Design, lambda design: design.key, 'design_quality', 'a design')


def append_journal(path: Path | None, design: Design) -> None:
    """Append a finished design to the journal (nothing without one)."""
    append_record(path, design)


def run_designs(mission: str, cells: Sequence[Cell], seeds: Sequence[int], pool: LocalBackend,
                post_eval: int, journal: Path | None) -> dict[Cell, list[Design]]:
    """Design every (cell, seed) the journal lacks; print a line per design."""
    done = read_journal(journal)
    objective = cached_mission(mission).objective.name
    problems = {cell: MissionProblem(method_by_name(cell.method, objective), cell.method,
                                     mission, pool, post_eval) for cell in cells}
    designs: dict[Cell, list[Design]] = {cell: [] for cell in cells}
    for seed in seeds:
        for cell in cells:
            design = done.get((mission, cell.method, cell.budget, seed, post_eval))
            if design is None:
                best, seconds = problems[cell].ours(cell.budget, seed)
                design = Design(mission, cell.method, cell.budget, seed, post_eval,
                                problems[cell].quality(best), best, seconds)
                append_journal(journal, design)
            designs[cell].append(design)
            print(f'{cell} seed {seed}: quality {design.quality:.4g} '
                  f'({design.seconds / 60:.1f} min)', flush=True)
    return designs


def _verdict(p_value: float, better: Cell) -> str:
    """What a one-sided test of "`better` designs better" concludes at 95 %."""
    if p_value < SIGNIFICANCE:
        return f'{better.method} designs better'
    return 'not told apart at 95 %'


def report(mission: str, designs: dict[Cell, list[Design]], seeds: str, post_eval: int) -> str:
    """The Markdown table: each cell's median and quartiles, and the one-sided test."""
    (first, first_designs), (second, second_designs) = designs.items()
    ours = [d.quality for d in first_designs]
    other = [d.quality for d in second_designs]
    p_value = float(ranksums(ours, other, alternative='greater').pvalue)
    p_reverse = float(ranksums(ours, other, alternative='less').pvalue)
    verdict, reverse = _verdict(p_value, first), _verdict(p_reverse, second)
    lines = [f'Design quality on {mission} (design seeds {seeds}; quality = mean score of a '
             f"design's best on {post_eval} fresh seeds, the same for every design). p: "
             f'one-sided Wilcoxon rank-sum test of "{first} designs better than {second}".', '',
             '| cell | designs | median | q1 | q3 | mean design time (min) |',
             '|---|---:|---:|---:|---:|---:|']
    for cell, cell_designs in designs.items():
        qualities = [d.quality for d in cell_designs]
        q1, median, q3 = np.percentile(qualities, [25, 50, 75])
        minutes = np.mean([d.seconds for d in cell_designs]) / 60
        lines.append(f'| {cell} | {len(qualities)} | {median:.4g} | {q1:.4g} | {q3:.4g} | '
                     f'{minutes:.1f} |')
    lines += ['', f'p = {p_value:.3f}: {verdict}. The reverse test ("{second} designs better '
              f'than {first}"): p = {p_reverse:.3f}, {reverse}.', '',
              'Quality of each design, by design seed:', '']
    lines += [f'- {cell}: {", ".join(f"{d.quality:.4g}" for d in cell_designs)}'
              for cell, cell_designs in designs.items()]
    return '\n'.join(lines) + '\n'


def main(argv: list[str] | None = None) -> int:
    """Run the designs, print and write the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--mission', default='aggregation')
    parser.add_argument('--cells', nargs=2, default=['maple:1000', 'chocolate:1350'],
                        metavar='METHOD:BUDGET')
    parser.add_argument('--seeds', default='1-10')
    parser.add_argument('--jobs', type=int, default=2)
    parser.add_argument('--post-eval', type=int, default=50)
    parser.add_argument('--journal', type=Path, default=None)
    parser.add_argument('--out', type=Path, default=None)
    args = parser.parse_args(argv)
    cells = [parse_cell(text, args.mission) for text in args.cells]
    if cells[0] == cells[1]:
        raise SystemExit('design_quality: the two cells are the same')
    try:
        seeds = parse_seed_ranges(args.seeds)
    except ValueError as error:
        raise SystemExit(f'design_quality: --seeds: {error}') from None
    with LocalBackend(args.jobs) as pool:
        designs = run_designs(args.mission, cells, seeds, pool, args.post_eval, args.journal)
    table = report(args.mission, designs, args.seeds, args.post_eval)
    print(table, end='')
    if args.out is not None:
        args.out.write_text(table)
    return 0


if __name__ == '__main__':
    sys.exit(main())
