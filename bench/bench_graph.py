"""Benchmark graph episodes (the deployment mirror) against the batch path, side by side.

Run: `ros2_ws/enter python bench/bench_graph.py [--duration-s 60] [--layouts 20,1,2,4]`.

One 20-robot aggregation episode (Chocolate software, seed 1) per layout of the controllers
(20 processes of one robot, then 1, 2 and 4 processes sharing the 20 robots), each as a real
graph in lockstep, measured from outside by a listener on the episode's ROS_DOMAIN_ID:

- start-up: from launching the processes to step 0 on /clock;
- speed: simulated seconds per wall second from step 0 to the final score;
- memory: the peak of the sum of the RSS of every process of the graph;
- total: launch to teardown, against the batch path's time for the same episode;
- with the recorder (1 process): the MCAP's size and the recorder's cost on speed.

The script runs itself inside a network namespace with only loopback when it may (root),
so DDS never leaves the machine; its sockets are bound to loopback in any case (dds_scope).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import importlib.resources
import os
from pathlib import Path
import shutil
import subprocess
import sys
import tempfile
import time

from maple_controller.ros import conversions, topics
from maple_design.episodes.missions import cached_mission
from maple_design.episodes.process_pool import run_episodes
from maple_design.episodes.spec import EpisodeSpec
from maple_design.ros.dds_scope import host_only_environment
from maple_design.ros.graph_runner import (
    free_domain_id,
    GraphProcesses,
    ScoreListener,
    start_graph,
)

SOFTWARE = ('--fsm-config --nstates 2 --s0 0 --rwm0 4 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.57 '
            '--s1 2 --n1 1 --n1x0 0 --c1x0 2 --p1x0 0.57')
NAMESPACE_FLAG = 'MAPLE_BENCH_IN_NETNS'
TIMEOUT_S = 240.0


@dataclass(frozen=True)
class GraphRun:
    """What one graph episode measured."""

    label: str
    processes: int
    startup_s: float
    stepping_s: float
    total_s: float
    peak_rss_mb: float
    score: float
    mcap_bytes: int = 0


def rss_mb(pids: list[int]) -> float:
    """Sum of the resident set sizes of `pids`, MB."""
    total_kb = 0
    for pid in pids:
        try:
            for line in Path(f'/proc/{pid}/status').read_text().splitlines():
                if line.startswith('VmRSS:'):
                    total_kb += int(line.split()[1])
        except FileNotFoundError:
            continue
    return total_kb / 1024.0


class Watcher(ScoreListener):
    """The launcher's ear on /tracking/score (which `start_graph` waits on), and on /clock."""

    def __init__(self, domain_id: int, duration_steps: int) -> None:
        super().__init__(domain_id, duration_steps)
        self.first_clock: tuple[float, int] | None = None
        self.node.create_subscription(topics.CLOCK.msg_type, topics.CLOCK.name,
                                      self._on_clock, topics.CLOCK.qos)

    def _on_clock(self, msg: object) -> None:
        if self.first_clock is None:
            self.first_clock = (time.monotonic(), conversions.clock_to_step(msg))

    def spin_once(self, timeout_s: float) -> None:
        """Take what has arrived, waiting up to `timeout_s`."""
        self.executor.spin_once(timeout_sec=timeout_s)


def watch(graph: GraphProcesses, watcher: Watcher) -> tuple[float, float]:
    """Spin until the tracker ends; return (time of the last score, peak RSS in MB)."""
    peak, next_sample, last_score = 0.0, 0.0, 0.0
    deadline = time.monotonic() + TIMEOUT_S
    while graph.processes['tracker'].poll() is None:
        problem = graph.failed()
        if problem is not None or time.monotonic() > deadline:
            raise RuntimeError(problem or 'the episode timed out')
        count = len(watcher.scores)
        watcher.spin_once(0.02)
        if len(watcher.scores) > count:
            last_score = time.monotonic()
        if time.monotonic() > next_sample:
            peak = max(peak, rss_mb([p.pid for p in graph.processes.values()]))
            next_sample = time.monotonic() + 0.5
    return last_score, peak


def run_graph(spec: EpisodeSpec, per_process: int, record: Path | None, label: str) -> GraphRun:
    """Run one graph episode with `per_process` robots per controller process."""
    with free_domain_id() as domain_id, tempfile.TemporaryDirectory() as logs:
        graph = GraphProcesses(domain_id, Path(logs))
        watcher = Watcher(domain_id, cached_mission(spec.mission).duration_steps)
        started = time.monotonic()
        try:
            start_graph(graph, spec, per_process, record, watcher)
            last_score, peak = watch(graph, watcher)
        finally:
            graph.stop()
            watcher.close()
        ended = time.monotonic()
    first_seen, first_step = watcher.first_clock or (started, 0)
    per_step = (last_score - first_seen) / max(1, round(spec_steps(spec)) - first_step)
    first = first_seen - first_step * per_step  # when step 0 went out
    return GraphRun(label, -(-20 // per_process), first - started, last_score - first,
                    ended - started, peak, watcher.scores[-1],
                    record.stat().st_size if record is not None else 0)


def spec_steps(spec: EpisodeSpec) -> float:
    """The control steps of `spec`'s episode."""
    return cached_mission(spec.mission).duration_steps


def mission_file(folder: Path, duration_s: float) -> Path:
    """Write the aggregation mission shortened to `duration_s`; return its path."""
    text = (importlib.resources.files('maple_sim') / 'missions' / 'aggregation.yaml').read_text()
    path = folder / 'aggregation.yaml'
    path.write_text(text.replace('duration_s: 120', f'duration_s: {duration_s:g}'))
    return path


def batch_time(spec: EpisodeSpec) -> tuple[float, float]:
    """Return (wall seconds, score) of the batch path for `spec`, pool start-up included."""
    started = time.monotonic()
    result = run_episodes([spec], jobs=1, batch_size=1)[0]
    return time.monotonic() - started, result.score


def report(runs: list[GraphRun], duration_s: float, batch_s: float, batch_score: float) -> str:
    """Return the side-by-side table and the summary lines."""
    lines = [f'graph episode: 20 robots, {duration_s:g} s of aggregation, Chocolate, lockstep',
             f'{"layout":<28}{"procs":>6}{"start-up s":>12}{"x real time":>13}'
             f'{"RSS MB":>9}{"total s":>9}{"graph/batch":>13}{"score":>8}']
    for run in runs:
        speed = duration_s / run.stepping_s if run.stepping_s > 0 else float('nan')
        lines.append(f'{run.label:<28}{run.processes:>6}{run.startup_s:>12.2f}{speed:>13.2f}'
                     f'{run.peak_rss_mb:>9.0f}{run.total_s:>9.2f}{run.total_s / batch_s:>13.1f}'
                     f'{run.score:>8.3g}')
    lines.append(f'{"batch path (1 worker)":<28}{"":>6}{"":>12}{duration_s / batch_s:>13.2f}'
                 f'{"":>9}{batch_s:>9.2f}{1.0:>13.1f}{batch_score:>8.3g}')
    recorded = [run for run in runs if run.mcap_bytes]
    plain = [run for run in runs if not run.mcap_bytes and run.processes == 1]
    if recorded and plain:
        overhead = recorded[0].stepping_s / plain[0].stepping_s - 1.0
        lines.append(f'MCAP per episode: {recorded[0].mcap_bytes / 1e6:.2f} MB '
                     f'({recorded[0].mcap_bytes / duration_s / 1e3:.0f} kB per simulated s); '
                     f'recorder overhead on stepping time: {overhead:+.0%}')
    return '\n'.join(lines)


def parse_arguments() -> argparse.Namespace:
    """Parse the command line."""
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--duration-s', type=float, default=60.0)
    parser.add_argument('--layouts', default='20,1,2,4',
                        help='controller processes per layout (each divides 20)')
    return parser.parse_args()


def in_loopback_namespace() -> None:
    """Re-run this script in a network namespace with only loopback, when permitted."""
    if os.environ.get(NAMESPACE_FLAG) or shutil.which('unshare') is None or os.geteuid() != 0:
        return
    os.environ[NAMESPACE_FLAG] = '1'
    command = ['unshare', '--net', '--', 'sh', '-c', 'ip link set lo up && exec "$@"', 'netns',
               sys.executable, *sys.argv]
    sys.exit(subprocess.call(command))


def main() -> int:
    """Measure every layout, then print the table."""
    in_loopback_namespace()
    args = parse_arguments()
    os.environ.update(host_only_environment(os.environ))
    with tempfile.TemporaryDirectory() as scratch:
        mission = mission_file(Path(scratch), args.duration_s)
        spec = EpisodeSpec(str(mission), 1, SOFTWARE, 'automode')
        batch_s, batch_score = batch_time(spec)
        runs = []
        for processes in (int(item) for item in args.layouts.split(',')):
            label = f'{20 // processes} robot(s) per process'
            runs.append(run_graph(spec, 20 // processes, None, label))
            print(f'  ... {label}: done', file=sys.stderr, flush=True)
        runs.append(run_graph(spec, 20, Path(scratch) / 'run.mcap', '20 per process + recorder'))
        print(report(runs, args.duration_s, batch_s, batch_score))
    return 0


if __name__ == '__main__':
    sys.exit(main())
