"""`ros2 run maple_design deploy`: one trial of control software on real e-puck2 robots.

ros2 run maple_design deploy --software FILE --mission NAME --robots epuck_01,epuck_02,...
[--tracking vrpn|markers [--marker-map FILE]] [--duration S] [--record DIR] [--seed S]
[--virtual-ground] [--calibration FOLDER] [--live-view PORT] [--plan]

Checks every input first (a mistake is one line and exit status 2), then prints what each
robot's Pi-puck must run (its driver, bridge and controller), and on the lab computer starts
the tracker, the recorder (--record) and live view (--live-view) and the lab tracker, which
starts every robot together at step 0 once all are tracked and connected. When the trial
ends (or a process dies, or Ctrl-C) it sends zero wheel commands to every robot's driver,
stops every process and prints the score. --plan prints the robots' commands and exits.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
import tempfile

from maple_controller.randomness import SeedError
from maple_controller.software.parameters import SoftwareError
from maple_controller.user_input import InputError
from maple_design.cli.arguments import (
    ArgumentParser,
    check_count,
    CountError,
    terminate_as_interrupt,
)
from maple_design.deploy.plan import (
    DeployError,
    lab_nodes,
    MISSION_FILE,
    plan_trial,
    robot_commands,
    TrialPlan,
)
from maple_sim.arena.mission import MissionError
from maple_tracking.tracked_poses import MarkerMapError

USER_ERRORS = (DeployError, MissionError, MarkerMapError, SoftwareError, InputError,
               SeedError, CountError, OSError)
START_WAIT_S = 120.0
"""The lab tracker waits this long for every robot (its own default); the trial then runs."""


def parser() -> argparse.ArgumentParser:
    """The command line of `deploy`."""
    commands = ArgumentParser(prog='ros2 run maple_design deploy', description=__doc__,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    commands.add_argument('--software', required=True,
                          help='the control software: an AutoMoDe string, or a file holding one')
    commands.add_argument('--mission', required=True, help='a shipped mission or a YAML file')
    commands.add_argument('--robots', required=True,
                          help="the robots' lab names, comma-separated, in contract order")
    commands.add_argument('--tracking', default='vrpn', help="'vrpn' (default) or 'markers'")
    commands.add_argument('--marker-map', default=None,
                          help='with --tracking markers: YAML {robot name: marker index}')
    commands.add_argument('--duration', type=float, default=None,
                          help="the trial's length in seconds (default: the mission's)")
    commands.add_argument('--record', type=Path, default=None,
                          help='write the trial to DIR/trial.mcap, with its score')
    commands.add_argument('--seed', type=int, default=1,
                          help="keys the virtual sensors' and controllers' draws (default 1)")
    commands.add_argument('--virtual-ground', action='store_true',
                          help='the robots have no ground module: the lab tracker computes it')
    commands.add_argument('--calibration', default='calibration',
                          help="the robots' calibration folder, on the Pi-pucks")
    commands.add_argument('--live-view', type=int, default=None, metavar='PORT',
                          help='serve the trial to Foxglove on ws://127.0.0.1:PORT')
    commands.add_argument('--plan', action='store_true',
                          help="print the robots' commands and exit; start nothing")
    return commands


def checked_plan(args: argparse.Namespace) -> TrialPlan:
    """Check every input and return the trial's plan (errors before anything starts)."""
    if args.live_view is not None:
        check_count('--live-view', args.live_view, 1, 65535)
    plan = plan_trial(args.software, args.mission, args.robots, tracking=args.tracking,
                      marker_map=args.marker_map, duration_s=args.duration,
                      record=args.record, seed=args.seed, virtual_ground=args.virtual_ground)
    if args.record is not None:
        args.record.mkdir(parents=True, exist_ok=True)
        if (args.record / 'trial.mcap').exists():
            raise DeployError(f'--record: {args.record / "trial.mcap"} exists; give another '
                              'folder')
    return plan


def robots_text(plan: TrialPlan, calibration: str) -> str:
    """Return what each robot's Pi-puck must run, robot by robot."""
    lines = []
    for robot, (name, commands) in enumerate(zip(plan.names, robot_commands(plan, calibration),
                                                 strict=True)):
        lines.append(f'# {name} (contract robot {robot}), on its Pi-puck:')
        lines += [f'  {command}' for command in commands]
    return '\n'.join(lines)


def run(plan: TrialPlan, args: argparse.Namespace, work: Path) -> float:
    """Write the mission the lab computer reads, start its processes, return the score."""
    from maple_design.ros.trial_runner import run_trial  # noqa: PLC0415 - rclpy only here

    mission_path = work / MISSION_FILE
    mission_path.write_text(plan.mission_source, encoding='utf-8')
    recording = None if args.record is None else args.record / 'trial.mcap'
    nodes = lab_nodes(plan, mission_path, recording, args.live_view)
    timeout = START_WAIT_S + plan.mission.duration_s * 2 + 60.0
    return run_trial(nodes, plan.names, plan.mission.duration_steps, work, timeout)


def main(argv: list[str] | None = None) -> int:
    """Run one lab trial; a user error is one line on stderr and exit status 2."""
    args = parser().parse_args(sys.argv[1:] if argv is None else argv)
    try:
        plan = checked_plan(args)
    except USER_ERRORS as error:
        print(f'deploy: {error}', file=sys.stderr)
        return 2
    print(robots_text(plan, args.calibration), flush=True)
    if args.plan:
        return 0
    from maple_design.ros.graph_runner import GraphError  # noqa: PLC0415 - rclpy only here

    with tempfile.TemporaryDirectory(prefix='maple-deploy-') as scratch:
        work = args.record if args.record is not None else Path(scratch)
        print(f'# lab computer: starting the tracker and the lab tracker (logs in {work}); '
              'the trial starts once every robot is tracked and connected', flush=True)
        try:
            with terminate_as_interrupt():
                score = run(plan, args, work)
        except GraphError as error:
            print(f'deploy: {error}', file=sys.stderr)
            return 1
        except KeyboardInterrupt:
            print('deploy: interrupted; every wheel was sent a stop', file=sys.stderr)
            return 130
    print(f'score {score:g}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
