"""`ros2 run maple_design study`: one of the paper's three studies, resumable, with its report.

    ros2 run maple_design study 1|2|3 --scale quick|paper|tiny [--jobs N] [--out DIR]
        [--resume DIR] [--missions foraging aggregation] [--dry-run]

Each design is a race run folder under DIR/designs/ (see `maple_design.studies.execution`);
interrupted at any moment, `--resume DIR` finishes the study exactly. At the end DIR holds
report.md, results.json and the figure as PNG and SVG. Before starting, the plan's size and
its expected run time (from throughput measured on this machine) are printed; `--dry-run`
stops there.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys
import tempfile
import time

from maple_controller.allocator import keep_freed_memory
from maple_design.cli import race
from maple_design.cli.arguments import ArgumentParser
from maple_design.design.run_folder import DESIGN_SUBSTEPS, RunConfig
from maple_design.episodes.process_pool import DEFAULT_BATCH_SIZE, EpisodePool
from maple_design.episodes.spec import EpisodeSpec
from maple_design.studies.execution import (
    create_study_folder,
    DesignRunner,
    mission_file,
    read_study_request,
    run_study,
    StudyRequest,
)
from maple_design.studies.plans import (
    MISSIONS,
    parse_scale,
    parse_study,
    PlanError,
    SIMULATION,
    StudyPlan,
)
from maple_design.studies.report import write_study_outputs
from maple_design.studies.results import collect_results

USER_ERRORS = (*race.USER_ERRORS, PlanError)
THROUGHPUT_SOFTWARE = '--fsm-config --nstates 1 --s0 0 --rwm0 50'
"""Exploration only: what the throughput is measured with (a typical episode's cost)."""
THROUGHPUT_EPISODES_PER_JOB = 4
TIMING_FILE = 'timing.json'


def parser() -> argparse.ArgumentParser:
    """The command line of `study`."""
    commands = ArgumentParser(prog='ros2 run maple_design study', description=__doc__,
                                       formatter_class=argparse.RawDescriptionHelpFormatter)
    commands.add_argument('study', nargs='?', help='1, 2 or 3 (read from DIR with --resume)')
    commands.add_argument('--scale', help='paper, quick or tiny (default quick)')
    commands.add_argument('--missions', nargs='+', help=f'default: {" ".join(MISSIONS)}')
    commands.add_argument('--jobs', type=int, default=1, help='worker processes')
    commands.add_argument('--batch-size', type=int, default=DEFAULT_BATCH_SIZE,
                          help=f'episodes per batch at most (default {DEFAULT_BATCH_SIZE})')
    commands.add_argument('--out', type=Path, help='the study folder (default studies/...)')
    commands.add_argument('--resume', type=Path, help='finish the study in this folder')
    commands.add_argument('--dry-run', action='store_true',
                          help='print the plan and its expected run time, run nothing')
    return commands


def request_of(args: argparse.Namespace) -> StudyRequest:
    """Return the study asked for (from the folder when resuming)."""
    if args.resume is not None:
        request = read_study_request(args.resume)
        if args.study is not None and parse_study(args.study) != request.study:
            raise PlanError(f'{args.resume} holds study {request.study}, not {args.study}')
        check_resume_options(args, request)
        return request
    if args.study is None:
        raise PlanError('say which study to run (1, 2 or 3), or --resume a study folder')
    request = StudyRequest(parse_study(args.study), parse_scale(args.scale or 'quick').value,
                           tuple(args.missions or MISSIONS))
    request.plan()
    return request


def check_resume_options(args: argparse.Namespace, request: StudyRequest) -> None:
    """Raise if --scale, --missions or --out, given with --resume, differ from the study's.

    Raises:
        PlanError: naming the option, the study's value and the one given.
    """
    if args.out is not None and args.out.resolve() != args.resume.resolve():
        raise PlanError(f'--out {args.out} with --resume {args.resume}: a resumed study stays '
                        'in its folder; drop --out')
    if args.missions is not None and tuple(args.missions) != request.missions:
        raise PlanError(f'--missions differs from the study\'s {" ".join(request.missions)} '
                        f'({args.resume}); a resumed study keeps its missions: drop it')
    if args.scale is not None and parse_scale(args.scale).value != request.scale:
        raise PlanError(f"--scale {args.scale} differs from the study's {request.scale} "
                        f'({args.resume}); a resumed study keeps its scale: drop it')


def study_folder(args: argparse.Namespace, request: StudyRequest) -> Path:
    """Return the study folder: --resume, --out, or studies/study<k>-<scale>."""
    if args.resume is not None:
        return args.resume
    return args.out if args.out is not None else Path('studies') / \
        f'study{request.study}-{request.scale}'


def measured_throughput(plan: StudyPlan, pool: EpisodePool, batch_size: int) -> float:
    """Return simulation runs per second on this machine with the pool's workers.

    Measured at the design sub-steps, which nearly all of a study's runs play (the
    assessments play the reference's).
    """
    with tempfile.TemporaryDirectory() as scratch:
        mission = mission_file(plan, Path(scratch), plan.missions[0], SIMULATION)
        count = THROUGHPUT_EPISODES_PER_JOB * pool.jobs
        specs = [EpisodeSpec(mission, seed, THROUGHPUT_SOFTWARE, substeps=DESIGN_SUBSTEPS)
                 for seed in range(count)]
        pool.run(specs[:2 * pool.jobs], 1)  # start every worker and load the mission
        started = time.monotonic()
        pool.run(specs, batch_size)
        return count / max(time.monotonic() - started, 1e-9)


def plan_summary(plan: StudyPlan, rate: float, jobs: int) -> str:
    """The lines printed before a study starts: its size and expected run time."""
    designs = sum(1 for d in plan.designs if not d.skipped) + len(plan.dummies)
    skipped = sum(1 for d in plan.designs if d.skipped)
    hours = plan.runs() / rate / 3600.0
    note = f", {skipped} designs not run (budget below the method's minimum)" if skipped else ''
    return (f'study {plan.study} at {plan.scale.value} scale: {designs} designs{note}, '
            f'{plan.runs()} simulation runs\nmeasured {rate:.2f} runs/s with --jobs {jobs}: '
            f'expected run time {hours:.2f} h ({hours / 24:.1f} days)')


def announce(index: int, count: int, what: str) -> None:
    """Say which design (or assessment) starts."""
    print(f'[{index}/{count}] {what}', file=sys.stderr, flush=True)


def design_runner(args: argparse.Namespace) -> DesignRunner:
    """Return the runner of one design: the race command's own `design`, with its defaults."""
    race_args = race.parser().parse_args(['--jobs', str(args.jobs),
                                          '--batch-size', str(args.batch_size)])

    def run(config: RunConfig, folder: Path) -> None:
        race.design(config, folder, race_args)
    return run


def record_timing(folder: Path, rate: float, jobs: int, elapsed_s: float) -> None:
    """Append this session's measured throughput and wall time to timing.json."""
    path = folder / TIMING_FILE
    sessions = json.loads(path.read_text()) if path.is_file() else []
    sessions.append({'measured_runs_per_s': rate, 'jobs': jobs, 'elapsed_s': elapsed_s})
    path.write_text(json.dumps(sessions, indent=2) + '\n')


def run(args: argparse.Namespace, request: StudyRequest, folder: Path) -> str:
    """Run (or finish) the study asked for in `folder`; return the closing lines."""
    plan = request.plan()
    if args.resume is None and not args.dry_run:
        create_study_folder(folder, request)
    with EpisodePool(args.jobs) as pool:
        rate = measured_throughput(plan, pool, args.batch_size)
        print(plan_summary(plan, rate, args.jobs), file=sys.stderr, flush=True)
        if args.dry_run:
            return 'dry run: nothing was run'
        started = time.monotonic()
        run_study(plan, folder, design_runner(args), pool, announce, args.batch_size)
    paths = write_study_outputs(collect_results(plan, folder), folder)
    elapsed_s = time.monotonic() - started
    record_timing(folder, rate, args.jobs, elapsed_s)
    return '\n'.join([f'study {plan.study} done in {elapsed_s:.0f} s:',
                      *(f'  {path}' for path in paths)])


def main(argv: list[str] | None = None) -> int:
    """Run the study; user errors are one line and exit 2; Ctrl-C says how to resume."""
    args = parser().parse_args(sys.argv[1:] if argv is None else argv)
    keep_freed_memory()  # batches step faster (maple_controller.allocator)
    folder = None
    try:
        race.check_workers(args)
        request = request_of(args)
        folder = study_folder(args, request)
        print(run(args, request, folder))
    except USER_ERRORS as error:
        print(f'study: {error}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        where = f' --resume {folder}' if folder is not None else ''
        print('\nstudy: interrupted; every finished evaluation is journaled. Resume with:\n'
              f'  ros2 run maple_design study{where}', file=sys.stderr)
        return 130
    return 0


if __name__ == '__main__':
    sys.exit(main())
