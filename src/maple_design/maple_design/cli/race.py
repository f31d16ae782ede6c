"""`ros2 run maple_design race`: design control software for a mission, end to end.

    ros2 run maple_design race --method maple --mission foraging --budget 5000 --seed 1
        [--jobs N] [--out DIR] [--resume DIR] [--profile automode] [--post-eval 50]
        [--backend local|dask] [--scheduler ADDRESS|local] [--cluster slurm|sge|pbs]
        [--cluster-config FILE] [--iterations N] [--digits N]

Writes a run folder (see `maple_design.design.run_folder`), resumable at any moment with
`--resume DIR`, and prints the best control software and its post-evaluation.
"""

from __future__ import annotations

import argparse
from dataclasses import asdict, fields
import json
from pathlib import Path
import sys
from types import MappingProxyType

import yaml

from maple_controller.allocator import keep_freed_memory
from maple_controller.modules.catalogue import CatalogueError, PROFILES
from maple_controller.randomness import SeedError
from maple_controller.software import BehaviourTree, ControlSoftware, StateMachine
from maple_controller.software.automode_string import format_software
from maple_controller.software.btcpp_xml import to_btcpp_xml
from maple_controller.software.dot import state_machine_to_dot, tree_to_dot
from maple_controller.software.parameters import SoftwareError
from maple_controller.software.yaml_format import to_yaml_dict
from maple_controller.user_input import excerpt, InputError
from maple_design.backends.backend import BackendError, SchedulerLostError
from maple_design.backends.cluster_config import ClusterConfigError, ClusterKind
from maple_design.backends.selection import (
    BackendKind,
    BackendOptions,
    check_backend_options,
    open_backend,
)
from maple_design.cli.arguments import (
    ArgumentParser,
    check_count,
    CountError,
    MAX_BATCH_SIZE,
    MAX_JOBS,
    terminate_as_interrupt,
)
from maple_design.cli.progress import ProgressBar
from maple_design.design.design_run import (
    check_design_budget,
    check_user_space,
    default_lookahead,
    DesignOutcome,
    DesignRun,
    method_for_run,
    post_evaluate,
    post_evaluation_tasks,
    recorded_post_evaluation,
)
from maple_design.design.journal import Journal, JournalError
from maple_design.design.plots import plot_progress
from maple_design.design.run_folder import (
    check_run_config,
    CONFIG_FILE,
    create_run_folder,
    default_run_folder,
    DESIGN_SUBSTEPS,
    read_run_config,
    RunConfig,
    RunConfigError,
    RunFolderError,
)
from maple_design.episodes.batch_runner import EpisodeError, run_batch
from maple_design.episodes.missions import cached_mission
from maple_design.episodes.process_pool import DEFAULT_BATCH_SIZE
from maple_design.episodes.spec import EpisodeSpec
from maple_design.episodes.summary import ScoreSummary
from maple_design.methods.evostick import EvolutionError
from maple_design.methods.methods import DesignMethod, MethodError, Optimiser
from maple_design.race.budget import BudgetError
from maple_design.race.parameter_file import ParameterFileError
from maple_design.race.parameter_space import DEFAULT_DIGITS, IRACE_DIGITS
from maple_design.race.settings import SettingsError
from maple_sim.arena.mission import MissionError
from maple_sim.physics.space import DEFAULT_SUBSTEPS
from maple_tracking.objectives import objective_for, ObjectiveError

USER_ERRORS = (MissionError, ObjectiveError, SoftwareError, SeedError, EpisodeError,
               CatalogueError, MethodError, BudgetError, EvolutionError, JournalError,
               RunFolderError, RunConfigError, ParameterFileError, BackendError,
               ClusterConfigError, SettingsError, InputError, CountError, OSError)
MAX_LOOKAHEAD = 65_536
"""Most episodes a race step is topped up to."""
OPTION_OF_FIELD = MappingProxyType({'post_eval': '--post-eval', 'record_count': '--record'})
"""The command-line option of a `RunConfig` field spelt otherwise than `--<field>`."""
RESUMED_OPTIONS = MappingProxyType({field.name: OPTION_OF_FIELD.get(field.name, f'--{field.name}')
                                    for field in fields(RunConfig)})
"""The options a resumed run takes from its config.json; given, they must agree with it."""


def parser() -> argparse.ArgumentParser:
    """The command line of `race`."""
    commands = ArgumentParser(prog='ros2 run maple_design race', description=__doc__,
                                       formatter_class=argparse.RawDescriptionHelpFormatter)
    commands.add_argument('--method', default='maple', help='maple, chocolate, evostick, ...')
    commands.add_argument('--mission', default='foraging', help='a shipped mission or a file')
    commands.add_argument('--budget', type=int, default=5000, help='simulation runs')
    commands.add_argument('--seed', type=int, default=1, help='the run seed')
    commands.add_argument('--jobs', type=int, default=1, help='worker processes')
    commands.add_argument('--batch-size', type=int, default=DEFAULT_BATCH_SIZE,
                          help=f'episodes per batch at most (default {DEFAULT_BATCH_SIZE})')
    commands.add_argument('--lookahead', type=int,
                          help='top up a race step that runs fewer episodes to this many with '
                          'the runs it foresees (default: 32 per job; 0: off; the '
                          'results are the same)')
    commands.add_argument('--out', type=Path, help='the run folder (default runs/...)')
    commands.add_argument('--resume', type=Path, help='finish the run in this folder')
    commands.add_argument('--profile', default='automode', choices=[p.name for p in PROFILES])
    commands.add_argument('--post-eval', type=int, default=50,
                          help='fresh seeds the best is assessed on (default 50)')
    commands.add_argument('--record', type=int, default=3, dest='record_count',
                          help='post-evaluation episodes recorded to MCAP (default 3)')
    commands.add_argument('--final-graph', action='store_true',
                          help='also play the best as a ROS 2 graph episode, recorded to MCAP')
    commands.add_argument('--substeps', type=int, default=DESIGN_SUBSTEPS,
                          help='physics sub-steps of the training episodes (default '
                          f'{DESIGN_SUBSTEPS}, from the sub-step study; post-evaluation plays '
                          f'{DEFAULT_SUBSTEPS})')
    commands.add_argument('--parameters', type=Path,
                          help="an irace parameter file replacing the method's search space")
    commands.add_argument('--iterations', type=int,
                          help="irace's nbIterations: race exactly N iterations (default: "
                          'floor(2 + log2 d) planned, more while the budget lasts); the '
                          'minimum budget irace computes falls with N')
    commands.add_argument('--digits', type=int, default=DEFAULT_DIGITS,
                          help='decimal places of real parameters, unless the parameter file '
                          f"has a [global] digits line (default {DEFAULT_DIGITS}, as AutoMoDe; "
                          f"irace's default is {IRACE_DIGITS})")
    commands.add_argument('--backend', default='local', choices=[k.value for k in BackendKind],
                          help='where episodes run: this machine or a Dask cluster')
    commands.add_argument('--scheduler', help='dask: tcp://HOST:PORT, tls://HOST:PORT, or '
                          'local (a Dask cluster of --jobs workers on 127.0.0.1)')
    commands.add_argument('--cluster', choices=[k.value for k in ClusterKind],
                          help='dask: submit the workers as batch jobs (needs --cluster-config)')
    commands.add_argument('--cluster-config', type=Path,
                          help='dask: YAML of queue settings and TLS certificates')
    return commands


def check_workers(args: argparse.Namespace) -> None:
    """Check the options that size the work, which the race and the study share.

    Raises:
        CountError: naming the option and its bounds.
    """
    check_count('--jobs', args.jobs, 1, MAX_JOBS)
    check_count('--batch-size', args.batch_size, 1, MAX_BATCH_SIZE)


def backend_options(args: argparse.Namespace) -> BackendOptions:
    """The backend the command line asks for."""
    return BackendOptions(args.backend, args.jobs, args.scheduler, args.cluster,
                          args.cluster_config)


def lookahead_of(args: argparse.Namespace) -> int:
    """The episodes a race step is topped up to: --lookahead, or 32 per worker."""
    if args.lookahead is None:
        return default_lookahead(args.jobs)
    return args.lookahead


def requested_config(args: argparse.Namespace) -> RunConfig:
    """The run the command line asks for, every setting checked against its bounds.

    Raises:
        RunConfigError: naming the option at fault.
    """
    parameters = None if args.parameters is None else str(args.parameters.resolve())
    config = RunConfig(args.method, args.mission, args.budget, args.seed, args.profile,
                       args.post_eval, args.record_count, parameters, args.substeps,
                       args.iterations, args.digits)
    return check_run_config(config, lambda name: OPTION_OF_FIELD.get(name, f'--{name}'))


def given_options(argv: list[str]) -> frozenset[str]:
    """The destinations of the options written on the command line (defaults excluded)."""
    explicit = parser()
    for action in explicit._actions:  # noqa: SLF001 - argparse has no public accessor
        action.default = argparse.SUPPRESS
    return frozenset(vars(explicit.parse_known_args(argv)[0]))


def check_resume_options(args: argparse.Namespace, given: frozenset[str],
                         config: RunConfig) -> None:
    """Raise if an option given with --resume asks for something other than the run's own.

    Raises:
        RunFolderError: naming the option, the run's value and the one given.
    """
    if 'out' in given and args.out.resolve() != args.resume.resolve():
        raise RunFolderError(f'--out {args.out} with --resume {args.resume}: a resumed run '
                             'stays in its folder; drop --out')
    recorded = asdict(config)
    asked = asdict(requested_config(args))
    for name, option in RESUMED_OPTIONS.items():
        if name in given and asked[name] != recorded[name]:
            raise RunFolderError(f"{option} {excerpt(asked[name])} differs from the run's "
                                 f'{excerpt(recorded[name])} ({args.resume / CONFIG_FILE}); '
                                 'a resumed run keeps its settings: drop the option')


def checked_method(config: RunConfig) -> DesignMethod:
    """Return the run's method, its parameter file (if any) probed once, at the door."""
    method = method_for_run(config)
    if config.parameters is not None:
        check_user_space(method, config.parameters)
    return method


def prepare(args: argparse.Namespace,
            given: frozenset[str] = frozenset()) -> tuple[RunConfig, Path]:
    """Check the request and return the run's configuration and folder (created if new).

    The folder is made only once every input is valid: the settings, the mission, the method
    and its parameter file, the budget (the backend options are checked before).
    """
    if args.resume is not None:
        config = read_run_config(args.resume)
        check_resume_options(args, given, config)
        checked_method(config)
        return config, args.resume
    config = requested_config(args)
    objective_for(cached_mission(config.mission))
    method = checked_method(config)
    try:
        check_design_budget(method, config.budget, config.iterations)
    except BudgetError as error:
        if method.optimiser is not Optimiser.ITERATED_RACE or config.iterations is not None:
            raise
        raise BudgetError(f'{error} (fewer --iterations lower it)') from None
    folder = args.out if args.out is not None else default_run_folder(config)
    return config, create_run_folder(folder, config)


def digits_notice(config: RunConfig) -> str | None:
    """One line when the run's parameter file rounds reals otherwise than irace (4 places)."""
    if config.parameters is None:
        return None
    space = method_for_run(config).space
    if space is None or space.digits == IRACE_DIGITS:
        return None
    return (f'race: {config.parameters}: real parameters are rounded to {space.digits} decimal '
            f"places, irace's default is {IRACE_DIGITS} (--digits, or [global] digits = N)")


def write_best(folder: Path, software: ControlSoftware) -> None:
    """Write the best software as AutoMoDe string, YAML, DOT and (trees) BT.CPP XML."""
    best = folder / 'best'
    best.mkdir(exist_ok=True)
    (best / 'software.txt').write_text(format_software(software) + '\n')
    (best / 'software.yaml').write_text(yaml.safe_dump(to_yaml_dict(software), sort_keys=False))
    if isinstance(software, BehaviourTree):
        (best / 'tree.xml').write_text(to_btcpp_xml(software))
        (best / 'software.dot').write_text(tree_to_dot(software))
    elif isinstance(software, StateMachine):
        (best / 'software.dot').write_text(state_machine_to_dot(software))


def write_outputs(folder: Path, config: RunConfig, outcome: DesignOutcome,
                  post_scores: list[float]) -> None:
    """Write the race log, progress plot, best software and post-evaluation scores."""
    (folder / 'race.log').write_text('\n'.join(outcome.log) + '\n')
    if outcome.method.optimiser is Optimiser.ITERATED_RACE:
        (folder / 'parameters.txt').write_text(outcome.method.grammar)
    if outcome.curve:
        used, best = zip(*outcome.curve, strict=True)
        plot_progress(folder / 'progress.png', used, best,
                      f'{config.method} on {config.mission}, seed {config.seed}')
    write_best(folder, outcome.best)
    post = folder / 'post-evaluation'
    post.mkdir(exist_ok=True)
    seeds = [task.seed for task in post_evaluation_tasks(len(post_scores))]
    summary = ScoreSummary.of(post_scores).as_dict() if post_scores else None
    (post / 'scores.json').write_text(json.dumps(
        {'software': format_software(outcome.best), 'seeds': seeds, 'scores': post_scores,
         'summary': summary}, indent=2) + '\n')


def design(config: RunConfig, folder: Path, args: argparse.Namespace) -> str:
    """Run (or finish) the design in `folder`; return the closing report."""
    bar = ProgressBar(config.budget + config.post_eval, 'runs')
    journal = Journal(folder / 'journal.sqlite', config.identity())
    with open_backend(backend_options(args)) as pool:
        try:
            run = DesignRun(config, journal, pool, args.batch_size, bar.advance,
                            lookahead_of(args))
            outcome = run.run()
            post_scores = post_evaluate(run, outcome.best, config.post_eval)
        finally:
            journal.close()
        bar.finish()
        write_outputs(folder, config, outcome, post_scores)
        recordings = recorded_post_evaluation(config, outcome.best, folder / 'post-evaluation',
                                              pool)
    report = closing_report(config, folder, outcome, post_scores, recordings)
    if args.final_graph:
        report += '\n' + final_graph_episode(config, folder, outcome.best, post_scores)
    return report


def final_graph_episode(config: RunConfig, folder: Path, best: ControlSoftware,
                        post_scores: list[float]) -> str:
    """Play the best on the first post-evaluation seed as a ROS 2 graph, recorded to MCAP.

    The graph's score must equal the batch path's for that seed; a difference is an error.
    """
    from maple_design.ros.graph_runner import GraphError, run_graph_episode  # noqa: PLC0415
    task = post_evaluation_tasks(1)[0]
    spec = EpisodeSpec(config.mission, task.seed, format_software(best), config.profile)
    record = folder / 'post-evaluation' / f'graph-seed{task.seed}.mcap'
    try:
        score = run_graph_episode(spec, record=record).score
    except GraphError as error:
        raise EpisodeError(f'final graph episode: {error}') from error
    batch = post_scores[0] if post_scores else run_batch([spec])[0].score
    if score != batch:
        raise EpisodeError(f'final graph episode scored {score}, the batch path {batch}: the '
                           'two paths must agree')
    return f'graph episode of the best on seed {task.seed}: {score:g} (= batch), {record}'


def closing_report(config: RunConfig, folder: Path, outcome: DesignOutcome,
                   post_scores: list[float], recordings: list[Path]) -> str:
    """The lines printed at the end of a run."""
    lines = [f'best {config.method} software for {config.mission} ({outcome.used} runs used):',
             f'  {format_software(outcome.best)}',
             f'  mean training score {outcome.training_score:.4g}']
    if post_scores:
        summary = ScoreSummary.of(post_scores)
        lines.append(f'  post-evaluation on {len(post_scores)} fresh seeds: mean '
                     f'{summary.mean:.4g}, median {summary.median:.4g}, quartiles '
                     f'{summary.q1:.4g} .. {summary.q3:.4g}')
    lines.append(f'run folder: {folder} ({len(recordings)} recordings in post-evaluation/)')
    return '\n'.join(lines)


def lost_scheduler_message(error: SchedulerLostError, folder: Path | None) -> str:
    """One line: what was lost and how to resume (after a newline if a bar is drawn)."""
    where = f' --resume {folder}' if folder is not None else ''
    newline = '\n' if sys.stderr.isatty() else ''
    return (f'{newline}race: {error}; every finished evaluation is in the journal: resume '
            f'(with any backend) with `ros2 run maple_design race{where}`')


def main(argv: list[str] | None = None) -> int:
    """Run the race; user errors are one line (exit 2), as is a lost scheduler (exit 3)."""
    argv = sys.argv[1:] if argv is None else argv
    args = parser().parse_args(argv)
    keep_freed_memory()  # batches step faster (maple_controller.allocator)
    folder = None
    try:
        check_workers(args)
        if args.lookahead is not None:
            check_count('--lookahead', args.lookahead, 0, MAX_LOOKAHEAD)
        check_backend_options(backend_options(args))
        config, folder = prepare(args, given_options(argv))
        notice = digits_notice(config)
        if notice is not None:
            print(notice, file=sys.stderr)
        with terminate_as_interrupt():
            print(design(config, folder, args))
    except SchedulerLostError as error:
        print(lost_scheduler_message(error, folder), file=sys.stderr)
        return 3
    except USER_ERRORS as error:
        print(f'race: {error}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        where = f' --resume {folder}' if folder is not None else ''
        print(f'\nrace: interrupted; every finished evaluation is in the journal. Resume with:'
              f'\n  ros2 run maple_design race{where}', file=sys.stderr)
        return 130
    return 0


if __name__ == '__main__':
    sys.exit(main())
