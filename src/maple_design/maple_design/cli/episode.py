"""`ros2 run maple_design episode`: run control software on a mission over many seeds, scored.

ros2 run maple_design episode --mission foraging --software "--fsm-config ..." --seeds 1-100
[--jobs 2] [--profile automode] [--batch-size 64] [--substeps 10] [--record DIR] [--json]
[--render out.png] [--graph [--robots-per-process K] [--live-view PORT]]

--render draws the episode of the first seed (batch path): the arena, floor and light, the
robots' trajectories and final poses with heading, and the score over time; `.png` is the
whole episode, `.gif` an animation with a frame every 10 steps (1 s).

--live-view PORT (with --graph, one episode at a time) serves each graph episode to Foxglove
on ws://127.0.0.1:PORT while it runs (`ros2 run maple_design live_view` in the graph).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
import json
from pathlib import Path
import sys
import time

from maple_controller.allocator import keep_freed_memory
from maple_controller.modules.catalogue import CatalogueError, profile_by_name, PROFILES
from maple_controller.randomness import SeedError
from maple_controller.software.parameters import SoftwareError
from maple_controller.software.source import canonical_string, load_software
from maple_controller.user_input import InputError
from maple_design.cli.arguments import (
    ArgumentParser,
    check_count,
    CountError,
    MAX_BATCH_SIZE,
    MAX_JOBS,
)
from maple_design.cli.progress import ProgressBar
from maple_design.cli.seed_ranges import parse_seed_ranges, SeedRangeError
from maple_design.design.run_folder import MAX_SUBSTEPS
from maple_design.episodes.batch_runner import EpisodeError, run_batch
from maple_design.episodes.missions import cached_mission
from maple_design.episodes.process_pool import DEFAULT_BATCH_SIZE, run_episodes
from maple_design.episodes.render import check_render_path, EpisodeRenderer, RenderError
from maple_design.episodes.spec import EpisodeResult, EpisodeSpec
from maple_design.episodes.summary import ScoreSummary
from maple_design.recording.episode_recording import recording_name
from maple_sim.arena.mission import MAX_ROBOTS, MissionError
from maple_sim.physics.space import DEFAULT_SUBSTEPS
from maple_tracking.objectives import objective_for, ObjectiveError

USER_ERRORS = (MissionError, ObjectiveError, SoftwareError, SeedRangeError, SeedError,
               EpisodeError, CatalogueError, RenderError, CountError, InputError, OSError)


def parser() -> argparse.ArgumentParser:
    """The command line of `episode`."""
    commands = ArgumentParser(prog='ros2 run maple_design episode', description=__doc__,
                                       formatter_class=argparse.RawDescriptionHelpFormatter)
    commands.add_argument('--mission', required=True, help='a shipped mission or a YAML file')
    commands.add_argument('--software', required=True,
                          help='an AutoMoDe string, or a file holding one (or YAML)')
    commands.add_argument('--seeds', default='1-10', help="e.g. '1-100' or '1,4,9-12'")
    commands.add_argument('--jobs', type=int, default=1, help='worker processes (default 1)')
    commands.add_argument('--profile', default='automode', choices=[p.name for p in PROFILES])
    commands.add_argument('--batch-size', type=int, default=DEFAULT_BATCH_SIZE)
    commands.add_argument('--substeps', type=int, default=DEFAULT_SUBSTEPS,
                          help=f'physics sub-steps per control step (default {DEFAULT_SUBSTEPS})')
    commands.add_argument('--record', type=Path, help='write one MCAP recording per episode')
    commands.add_argument('--json', action='store_true', help='print one JSON object')
    commands.add_argument('--render', type=Path, metavar='FILE.png|FILE.gif',
                          help="draw the first seed's episode (arena, trajectories, score)")
    commands.add_argument('--graph', action='store_true',
                          help='run each episode as a ROS 2 graph (the deployment mirror)')
    commands.add_argument('--robots-per-process', type=int, default=None,
                          help='graph mode: robots hosted per controller process (default all)')
    commands.add_argument('--live-view', type=int, default=None, metavar='PORT',
                          help='graph mode: serve each episode to Foxglove on '
                               'ws://127.0.0.1:PORT while it runs')
    return commands


def check_live_view(commands: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Refuse --live-view without --graph, or with graphs run side by side on one port."""
    if args.live_view is None:
        return
    if not args.graph:
        commands.error('--live-view needs --graph (the batch path has no live topics)')
    if args.jobs != 1:
        commands.error('--live-view runs one graph at a time on its port: leave --jobs at 1')
    check_count('--live-view', args.live_view, 1, 65535)


def episode_specs(args: argparse.Namespace) -> list[EpisodeSpec]:
    """Check every input and return the episodes to run (errors before any work starts)."""
    mission = cached_mission(args.mission)
    objective_for(mission)
    profile_by_name(args.profile)
    software = canonical_string(load_software(args.software))
    check_count('--jobs', args.jobs, 1, MAX_JOBS)
    check_count('--batch-size', args.batch_size, 1, MAX_BATCH_SIZE)
    check_count('--substeps', args.substeps, 1, MAX_SUBSTEPS)
    if args.robots_per_process is not None:
        check_count('--robots-per-process', args.robots_per_process, 1, MAX_ROBOTS)
    seeds = parse_seed_ranges(args.seeds)
    if args.render is not None:
        check_render_path(args.render)
    if args.record is not None:  # folders are made only once every input is valid
        _check_writable(args.record)
    if args.render is not None:
        _check_writable(args.render.parent)
    return [EpisodeSpec(args.mission, seed, software, args.profile, args.substeps)
            for seed in seeds]


def _check_writable(folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    probe = folder / '.maple-write-probe'
    probe.write_text('')
    probe.unlink()


def render_first_episode(specs: list[EpisodeSpec], path: Path) -> None:
    """Run the first seed's episode again on the batch path, drawing it to `path`."""
    spec = specs[0]
    title = f'{spec.mission}, seed {spec.seed}, {spec.profile}: {spec.software}'
    run_batch([spec], EpisodeRenderer(path, cached_mission(spec.mission), title=title))


def run_graph_episodes(specs: list[EpisodeSpec], args: argparse.Namespace,
                       progress: Callable[[int], None]) -> list[EpisodeResult]:
    """Run each episode as its own ROS 2 graph, `--jobs` graphs at a time."""
    from maple_design.ros.graph_runner import GraphError, run_graph_episode  # noqa: PLC0415

    def one(spec: EpisodeSpec) -> EpisodeResult:
        record = None if args.record is None else args.record / recording_name(spec)
        try:
            result = run_graph_episode(spec, args.robots_per_process, record,
                                       live_view_port=args.live_view)
        except GraphError as error:
            raise EpisodeError(f'graph episode of seed {spec.seed}: {error}') from error
        progress(1)
        return result

    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        return list(pool.map(one, specs))


def report(args: argparse.Namespace, specs: list[EpisodeSpec], scores: list[float],
           episodes_per_s: float) -> str:
    """Return the per-seed table and summary, or one JSON object with --json."""
    summary = ScoreSummary.of(scores)
    if args.json:
        return json.dumps({
            'mission': args.mission, 'software': specs[0].software, 'profile': args.profile,
            'substeps': args.substeps,
            'seeds': [spec.seed for spec in specs], 'scores': scores,
            'summary': summary.as_dict(), 'episodes_per_s': episodes_per_s})
    lines = [f'{"seed":>8}  score'] + [f'{s.seed:>8}  {v:g}' for s, v in zip(specs, scores,
                                                                               strict=True)]
    lines.append(f'{len(scores)} episodes of {args.mission}: mean {summary.mean:.4g}, median '
                 f'{summary.median:.4g}, quartiles {summary.q1:.4g} .. {summary.q3:.4g} '
                 f'({episodes_per_s:.2f} episodes/s)')
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the episodes; a user error is one line on stderr and exit status 2."""
    commands = parser()
    args = commands.parse_args(sys.argv[1:] if argv is None else argv)
    keep_freed_memory()  # batches step faster (maple_controller.allocator)
    try:
        check_live_view(commands, args)
        specs = episode_specs(args)
        bar = ProgressBar(len(specs), 'episodes')
        started = time.monotonic()
        if args.graph:
            results = run_graph_episodes(specs, args, bar.advance)
        else:
            results = run_episodes(specs, jobs=args.jobs, batch_size=args.batch_size,
                                   progress=bar.advance, record_dir=args.record)
        rate = len(specs) / max(time.monotonic() - started, 1e-9)
        if args.render is not None:
            render_first_episode(specs, args.render)
    except USER_ERRORS as error:
        print(f'episode: {error}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print('episode: interrupted', file=sys.stderr)
        return 130
    print(report(args, specs, [result.score for result in results], rate))
    return 0


if __name__ == '__main__':
    sys.exit(main())
