"""`ros2 run maple_design study`: one of the paper's three studies, unit by unit, with its report.

    ros2 run maple_design study 1|2|3 [--scale reference|tiny|paper] [--jobs N]
        [--for 150m | --units N] [--at-once N] [--missions foraging aggregation]
        [--records DIR] [--work DIR] [--out DIR]
    ros2 run maple_design study K --status | --report | --dry-run | --verify N [--verify-seed S]

A study is a set of design units, each keyed by (method, mission, budget, seed). Run, it
designs the next units without a record, several at once over one pool, and writes a small
record per finished unit into the records folder (docs/results/designs/ at the reference
scale: commit them). A unit cut off by --for, Ctrl-C or a kill writes no record; its journal in
the work folder resumes it next time. --report writes report.md, results.json and the figure
from the records alone; --verify re-runs sampled units on this commit and compares.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
import json
from pathlib import Path
import re
import shutil
import sys
import tempfile
import time

from maple_controller.allocator import keep_freed_memory
from maple_controller.user_input import excerpt
from maple_design.cli import race
from maple_design.cli.arguments import ArgumentParser, check_count, terminate_as_interrupt
from maple_design.design.design_run import default_lookahead
from maple_design.design.run_folder import DESIGN_SUBSTEPS
from maple_design.episodes.process_pool import DEFAULT_BATCH_SIZE
from maple_design.episodes.shared_pool import SharedPool
from maple_design.episodes.spec import EpisodeSpec
from maple_design.studies.campaign import Campaign, Limits, UnitContext, UnitError
from maple_design.studies.plans import (
    MISSIONS,
    parse_scale,
    parse_study,
    PlanError,
    Scale,
    SIMULATION,
    study_plan,
    StudyPlan,
)
from maple_design.studies.records import (
    read_records,
    RecordError,
    source_commit,
    this_machine,
    UnitRecord,
)
from maple_design.studies.report import (
    claims_overview,
    replace_overview,
    REPORT_FILE,
    RESULTS_FILE,
    write_study_outputs,
)
from maple_design.studies.results import collect_results
from maple_design.studies.units import (
    campaign_units,
    DesignUnit,
    mission_file,
    study_units,
    UnitKey,
)
from maple_design.studies.verification import (
    append_check,
    Check,
    differences,
    pick_units,
    read_checks,
    VerificationError,
)

USER_ERRORS = (*race.USER_ERRORS, PlanError, RecordError, UnitError)
THROUGHPUT_SOFTWARE = '--fsm-config --nstates 1 --s0 0 --rwm0 50'
"""Exploration only: what the throughput is measured with (a typical episode's cost)."""
THROUGHPUT_EPISODES_PER_JOB = 8
MAX_AT_ONCE = 64
MAX_DURATION_S = 30 * 24 * 3600
VERIFICATION_FILE = 'verification.json'
DURATION = re.compile(r'^(?:(\d+)h)?(?:(\d+)m)?(?:(\d+)s)?$')


def parser() -> argparse.ArgumentParser:
    """The command line of `study`."""
    commands = ArgumentParser(prog='ros2 run maple_design study', description=__doc__,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    commands.add_argument('studies', nargs='*', metavar='study',
                          help='1, 2 or 3; several run their units together (shared ones once)')
    commands.add_argument('--scale', default='reference',
                          help='reference (default), tiny, or paper (sizes only)')
    commands.add_argument('--missions', nargs='+', help=f'default: {" ".join(MISSIONS)}')
    commands.add_argument('--jobs', type=int, default=1, help='worker processes')
    commands.add_argument('--batch-size', type=int, default=DEFAULT_BATCH_SIZE,
                          help=f'episodes per batch at most (default {DEFAULT_BATCH_SIZE})')
    commands.add_argument('--for', dest='duration', metavar='DURATION',
                          help='stop before this much time is up, e.g. 150m, 2h30m, 90s')
    commands.add_argument('--units', type=int, help='run at most this many undone units')
    commands.add_argument('--at-once', type=int,
                          help='units designed at once over the pool (default 3 per job)')
    commands.add_argument('--records', type=Path, help='the records folder (default: '
                          'docs/results/designs/ of this repository at the reference scale, '
                          'studies/<scale>/records/ otherwise)')
    commands.add_argument('--work', type=Path,
                          help='run folders and journals (default studies/<scale>/work)')
    commands.add_argument('--out', type=Path, help='where --report writes (default: '
                          'docs/results/study<k>/ at the reference scale, '
                          'studies/<scale>/study<k>/ otherwise)')
    actions = commands.add_mutually_exclusive_group()
    actions.add_argument('--status', action='store_true',
                         help='print done / left per cell and the time left; run nothing')
    actions.add_argument('--report', action='store_true',
                         help='write the report, data and figure from the records; run nothing')
    actions.add_argument('--verify', type=int, metavar='N',
                         help='re-run N recorded units on this commit and compare')
    actions.add_argument('--dry-run', action='store_true',
                         help='print the plan and its expected run time, run nothing')
    commands.add_argument('--verify-seed', type=int, default=1,
                          help='the seed that picks the units --verify re-runs (default 1)')
    return commands


def parse_duration(text: str) -> float:
    """Return the seconds of a duration such as 150m, 2h30m or 90s.

    Raises:
        PlanError: naming the option and the expected form.
    """
    match = DURATION.match(text.strip()) if text.strip() else None
    if match is None or not any(match.groups()):
        raise PlanError(f'--for {excerpt(text, 40)}: expected a duration such as 150m, 2h30m '
                        'or 90s')
    hours, minutes, seconds = (int(group or 0) for group in match.groups())
    total = hours * 3600 + minutes * 60 + seconds
    if not 0 < total <= MAX_DURATION_S:
        raise PlanError(f'--for {excerpt(text, 40)} must be more than 0 s and at most 30 days')
    return float(total)


def repository_root() -> Path | None:
    """Return the checkout these sources live in, or None (an installed copy)."""
    here = Path(__file__).resolve()
    for folder in here.parents:
        if (folder / 'ros2_ws').is_dir() and (folder / 'src' / 'maple_design').is_dir():
            return folder
    return None


def default_folder(args: argparse.Namespace, scale: Scale, tail: str) -> Path:
    """Return a default folder: in the repository's docs/results at the reference scale."""
    if scale is Scale.REFERENCE and tail != 'work':
        root = repository_root()
        if root is None:
            raise PlanError('this installation is no repository checkout: give --records '
                            'and --out for the reference scale')
        return root / 'docs' / 'results' / ('designs' if tail == 'records' else tail)
    return Path('studies') / scale.value / tail


def folders(args: argparse.Namespace, scale: Scale) -> tuple[Path, Path]:
    """Return the records and work folders of the command."""
    records = args.records or default_folder(args, scale, 'records')
    return records, args.work or default_folder(args, scale, 'work')


def report_folder(args: argparse.Namespace, plan: StudyPlan, several: bool) -> Path:
    """Return where the report of `plan` goes: --out (under study<k>/ if several studies)."""
    if args.out is None:
        return default_folder(args, plan.scale, f'study{plan.study}')
    return args.out / f'study{plan.study}' if several else args.out


def checked_plans(args: argparse.Namespace) -> list[StudyPlan]:
    """Return the plans asked for, every option checked.

    Raises:
        PlanError, CountError: naming the option.
    """
    race.check_workers(args)
    if not args.studies:
        raise PlanError('say which study to run (1, 2 or 3)')
    if len(args.studies) > 3:
        raise PlanError('at most the three studies 1 2 3')
    studies = sorted({parse_study(study) for study in args.studies})
    scale = parse_scale(args.scale)
    plans = [study_plan(study, scale, tuple(args.missions or MISSIONS)) for study in studies]
    if args.units is not None:
        check_count('--units', args.units, 1, 100_000)
    if args.at_once is not None:
        check_count('--at-once', args.at_once, 1, MAX_AT_ONCE)
    if args.verify is not None:
        check_count('--verify', args.verify, 1, 10_000)
    if args.duration is not None:
        parse_duration(args.duration)
    if scale is Scale.PAPER and not args.dry_run:
        raise PlanError('the paper scale is for --dry-run (sizes); run the reference scale, '
                        'or the paper scale on a cluster one unit at a time with `race`')
    return plans


def study_records(plans: Sequence[StudyPlan], records: Path
                  ) -> tuple[list[DesignUnit], dict[UnitKey, UnitRecord]]:
    """Return the plans' units (shared ones once, in round robin) and the records of those done.

    Raises:
        PlanError: if two studies plan one unit with different assessments.
    """
    units = campaign_units(plans)
    return units, read_records(records, [unit.key for unit in units])


def status_lines(label: str, units: Sequence[DesignUnit],
                 done: dict[UnitKey, UnitRecord], jobs: int) -> list[str]:
    """Return done / left per cell, runs done and left, and the time left at the measured rate."""
    cells: dict[tuple[str, str, int], list[int]] = {}
    for unit in units:
        cell = cells.setdefault((unit.key.method, unit.key.mission, unit.key.budget), [0, 0])
        cell[0 if unit.key in done else 1] += 1
    lines = [f'{label}: {len(done)} of {len(units)} units recorded',
             '  cell                                 done  left']
    lines += [f'  {f"{method}-{mission}-{budget}":<36} {d:>4}  {left:>4}'
              for (method, mission, budget), (d, left) in cells.items()]
    runs_done = sum(unit.runs for unit in units if unit.key in done)
    runs_left = sum(unit.runs for unit in units if unit.key not in done)
    lines.append(f'  runs: {runs_done} done, {runs_left} left')
    cpu = sum(record.cpu_s for record in done.values())
    if runs_done and cpu > 0:
        left_h = runs_left * cpu / runs_done / jobs / 3600
        lines.append(f'  time left at the measured {cpu / runs_done * 1000:.1f} ms of CPU per run'
                     f' with --jobs {jobs}: {left_h:.1f} h')
    else:
        lines.append('  time left: no record yet to measure the rate from')
    return lines


def measured_throughput(plan: StudyPlan, pool: SharedPool, work: Path) -> float:
    """Return simulation runs per second with the pool's workers (exploration episodes)."""
    mission = mission_file(plan, work, plan.missions[0], SIMULATION)
    count = THROUGHPUT_EPISODES_PER_JOB * pool.jobs
    specs = [EpisodeSpec(mission, seed, THROUGHPUT_SOFTWARE, substeps=DESIGN_SUBSTEPS)
             for seed in range(count)]
    pool.run(specs[:2 * pool.jobs])  # start every worker and load the mission
    started = time.monotonic()
    pool.run(specs)
    return count / max(time.monotonic() - started, 1e-9)


def plan_lines(plan: StudyPlan) -> list[str]:
    """Return what a study's plan runs: its units, runs, and cells run otherwise or not."""
    units = study_units(plan)
    designs = plan.settings.study1_designs if plan.study == 1 else plan.settings.designs
    skipped = sorted({(d.method, d.budget, d.skipped) for d in plan.designs if d.skipped})
    fewer = sorted({(d.method, d.budget, d.iterations) for d in plan.designs if d.iterations})
    budgets = ', '.join(f'{run} (paper {paper})' for paper, run in plan.budgets)
    return [f'study {plan.study} at {plan.scale.value} scale: {", ".join(plan.methods)} on '
            f'{", ".join(plan.missions)}; {designs} designs per cell at {budgets} runs; '
            f'{len(plan.dummies)} dummies at {plan.settings.dummy_budget} runs; every best '
            f'assessed on {plan.settings.assessment_runs} fresh seeds per environment; '
            f'{len(units)} units, {sum(unit.runs for unit in units)} simulation runs',
            *(f"  {method} at {budget} runs: {iterations} race iterations (irace's "
              'nbIterations; its default does not fit the budget)'
              for method, budget, iterations in fewer),
            *(f'  not run: {method} at {budget} runs: {reason}'
              for method, budget, reason in skipped)]


def dry_run(args: argparse.Namespace, plans: Sequence[StudyPlan]) -> str:
    """Print the plans' sizes and their expected run time on this machine."""
    units = campaign_units(plans)
    runs = sum(unit.runs for unit in units)
    with tempfile.TemporaryDirectory() as scratch, SharedPool(args.jobs, args.batch_size) as pool:
        rate = measured_throughput(plans[0], pool, Path(scratch))
    hours = runs / rate / 3600
    lines = [line for plan in plans for line in plan_lines(plan)]
    lines.append(f'together: {len(units)} units (shared ones once), {runs} simulation runs; '
                 f'measured {rate:.2f} runs/s with --jobs {args.jobs}: expected {hours:.2f} h '
                 f'({hours / 24:.1f} days)')
    return '\n'.join(lines)


def announce(line: str) -> None:
    """Print a campaign event with the time."""
    print(f'[{time.strftime("%H:%M:%S")}] {line}', file=sys.stderr, flush=True)


def unit_context(args: argparse.Namespace, plan: StudyPlan, work: Path,
                 pool: SharedPool) -> UnitContext:
    """Return what every unit of this command shares."""
    return UnitContext(plan, work, pool, default_lookahead(args.jobs), race.write_outputs,
                       source_commit(), this_machine())


def run_units(args: argparse.Namespace, plans: Sequence[StudyPlan], records: Path,
              work: Path) -> str:
    """Design the next undone units within the limits; return the closing lines."""
    units, done = study_records(plans, records)
    left = [unit for unit in units if unit.key not in done]
    started = time.monotonic()
    deadline = None if args.duration is None else started + parse_duration(args.duration)
    at_once = args.at_once or 3 * args.jobs
    with SharedPool(args.jobs, args.batch_size) as pool:
        campaign = Campaign(unit_context(args, plans[0], work, pool), records, at_once, announce)
        finished = campaign.run(left, Limits(deadline, args.units))
        simulated = pool.simulated
    elapsed = time.monotonic() - started
    return (f'{studies_label(plans)}: {len(finished)} unit(s) recorded in {records} this session '
            f'({len(done) + len(finished)} of {len(units)}), {len(campaign.cut_off)} cut off; '
            f'{simulated} episodes in {elapsed:.0f} s ({simulated / max(elapsed, 1e-9):.2f}/s)')


def verify(args: argparse.Namespace, plans: Sequence[StudyPlan], records: Path,
           work: Path) -> str:
    """Re-run sampled recorded units on this commit and compare them with their records."""
    units, done = study_records(plans, records)
    picked = pick_units(list(done), args.verify, args.verify_seed)
    if not picked:
        raise PlanError(f'no recorded unit of {studies_label(plans)} in {records} to verify')
    announce('verifying ' + ', '.join(key.name for key in picked))
    commit = source_commit()
    scratch = work / f'verify-{commit[:12]}'
    shutil.rmtree(scratch, ignore_errors=True)  # re-run from scratch, not from a journal
    chosen = [unit for unit in units if unit.key in picked]
    with SharedPool(args.jobs, args.batch_size) as pool:
        campaign = Campaign(unit_context(args, plans[0], scratch, pool), scratch / 'records',
                            args.at_once or 3 * args.jobs, announce)
        reruns = {record.key: record for record in campaign.run(chosen, Limits())}
    found = {key.name: differences(done[key], reruns[key]) for key in picked}
    mismatched = {name: fields for name, fields in found.items() if fields}
    append_check(records.parent / VERIFICATION_FILE,
                 Check(commit, tuple(key.name for key in picked), tuple(mismatched)))
    if mismatched:
        raise VerificationError('re-run on this commit, these units differ from their records '
                                 "(do not combine their records with this commit's): " +
                                 '; '.join(f'{name} ({", ".join(fields)})'
                                           for name, fields in mismatched.items()))
    return f'verified {len(picked)} unit(s) on {commit}: all match their records'


def report(plan: StudyPlan, records: Path, out: Path) -> str:
    """Write the study's report, data and figure from the records; return the closing lines."""
    _, done = study_records([plan], records)
    results = collect_results(plan, done)
    out.mkdir(parents=True, exist_ok=True)
    checks = read_checks(records.parent / VERIFICATION_FILE)
    paths = write_study_outputs(results, out, checks)
    recorded, planned = results.designs
    return '\n'.join([f'study {plan.study}: report of {recorded} of {planned} designs:',
                      *(f'  {path}' for path in paths)])


def update_overview(root: Path) -> str:
    """Rewrite the claims table of the repository's docs/studies.md from the committed results."""
    results = root / 'docs' / 'results'
    documents = {k: json.loads((results / f'study{k}' / RESULTS_FILE).read_text())
                 for k in (1, 2, 3) if (results / f'study{k}' / RESULTS_FILE).is_file()}
    studies_md = root / 'docs' / 'studies.md'
    table = claims_overview(documents, {k: f'results/study{k}/{REPORT_FILE}' for k in documents})
    text = replace_overview(studies_md.read_text(), table)
    if text is None:
        return f'{studies_md}: no claims table markers, the table is not updated'
    studies_md.write_text(text)
    return f'{studies_md}: claims table of studies {", ".join(map(str, documents))} updated'


def studies_label(plans: Sequence[StudyPlan]) -> str:
    """'study 2' or 'studies 1, 2, 3', with the scale."""
    numbers = ', '.join(str(plan.study) for plan in plans)
    return f'{"study" if len(plans) == 1 else "studies"} {numbers} at {plans[0].scale.value} scale'


def run(args: argparse.Namespace) -> str:
    """Do what the command line asks; return the closing lines."""
    plans = checked_plans(args)
    if args.dry_run:
        return dry_run(args, plans)
    records, work = folders(args, plans[0].scale)
    if args.status:
        blocks = [status_lines(studies_label([plan]), *study_records([plan], records), args.jobs)
                  for plan in plans]
        if len(plans) > 1:
            blocks.append(status_lines(f'{studies_label(plans)} together',
                                       *study_records(plans, records), args.jobs))
        return '\n'.join(line for block in blocks for line in block)
    if args.report:
        lines = [report(plan, records, report_folder(args, plan, len(plans) > 1))
                 for plan in plans]
        root = repository_root()
        if plans[0].scale is Scale.REFERENCE and args.out is None and root is not None:
            lines.append(update_overview(root))
        return '\n'.join(lines)
    if args.verify is not None:
        return verify(args, plans, records, work)
    return run_units(args, plans, records, work)


def main(argv: list[str] | None = None) -> int:
    """Run the command; user errors are one line and exit 2; an interrupt says what is kept."""
    args = parser().parse_args(sys.argv[1:] if argv is None else argv)
    keep_freed_memory()  # batches step faster (maple_controller.allocator)
    try:
        with terminate_as_interrupt():
            print(run(args))
    except VerificationError as error:
        print(f'study: {error}', file=sys.stderr)
        return 1
    except USER_ERRORS as error:
        print(f'study: {error}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print('\nstudy: interrupted; finished units are recorded, and the journals in the work '
              'folder resume the others: run the same command again', file=sys.stderr)
        return 130
    return 0


if __name__ == '__main__':
    sys.exit(main())
