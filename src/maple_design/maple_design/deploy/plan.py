"""A lab trial planned before anything starts: its inputs checked, and what runs where.

Pure (no rclpy): `plan_trial` checks every input of `deploy` (the software, the mission and
its swarm size against the robots named, their names, the tracking and its marker map, the
duration, the seed) and returns a `TrialPlan`; `robot_commands` says what each robot's
Pi-puck must run, and `lab_nodes` what the lab computer starts, with the parameters that tie
them together (the robots' order is the contract's: the k-th name is robot k).
"""

from __future__ import annotations

from dataclasses import dataclass
import importlib.resources
from pathlib import Path
import re
import shlex

import yaml

from maple_controller.driver_bridge import driver_namespace, driver_remappings
from maple_controller.reference_model import CONTROL_PERIOD_S
from maple_controller.software.source import canonical_string, load_software
from maple_controller.user_input import read_text_file
from maple_sim.arena.mission import load_mission, Mission, parse_mission, shipped_missions
from maple_sim.arena.mission_yaml import parse_yaml
from maple_tracking.tracked_poses import load_marker_map

ROBOT_NAME = re.compile(r'[A-Za-z][A-Za-z0-9_]*')
"""A lab name is one ROS name token: it becomes part of topic names (/driver/<name>/...)."""
TRACKINGS = ('vrpn', 'markers')
MAX_SEED = 2**31 - 1
MISSION_FILE = 'mission.yaml'


class DeployError(ValueError):
    """A mistake in deploy's inputs; the message names the option or file, in one line."""


@dataclass(frozen=True)
class NodeLaunch:
    """One process of the lab computer: `ros2 run package executable` with ROS parameters."""

    name: str
    package: str
    executable: str
    parameters: tuple[tuple[str, object], ...]


@dataclass(frozen=True)
class TrialPlan:
    """A checked lab trial.

    Attributes:
        mission: the mission the trial plays (its duration possibly shortened).
        mission_source: the mission's YAML, as the lab computer's nodes will read it.
        names: the robots' lab names, in contract order.
        software: the control software as its canonical AutoMoDe string.
        profile: the module profile.
        seed: keys the virtual sensors' draws and the controllers' own.
        tracking: 'vrpn' or 'markers'.
        marker_map: the markers' map file (markers only), else None.
        virtual_ground: the lab tracker computes every robot's ground reading.
        record: the folder of the trial's MCAP recording, or None.
    """

    mission: Mission
    mission_source: str
    names: tuple[str, ...]
    software: str
    profile: str
    seed: int
    tracking: str
    marker_map: Path | None
    virtual_ground: bool
    record: Path | None


def parse_robot_names(text: str, swarm_size: int) -> tuple[str, ...]:
    """Return the robots' names in `text` ('epuck_01,epuck_02,...'), checked.

    Raises:
        DeployError: on an empty or malformed name, a name given twice, or a count other
            than the mission's swarm size.
    """
    names = tuple(name.strip() for name in text.split(','))
    for name in names:
        if not ROBOT_NAME.fullmatch(name):
            raise DeployError(f"--robots: '{name}' is not a robot name (a letter, then "
                              'letters, digits or _)')
    twice = sorted({name for name in names if names.count(name) > 1})
    if twice:
        raise DeployError(f'--robots: {", ".join(twice)} named more than once')
    if len(names) != swarm_size:
        raise DeployError(f"--robots: {len(names)} robots named, but the mission's swarm has "
                          f'{swarm_size} (set robots: count: in a mission file of your own)')
    return names


def mission_text(name_or_path: str) -> tuple[str, str]:
    """Return (source label, YAML text) of a shipped mission's name or a mission file."""
    if name_or_path in shipped_missions():
        resource = importlib.resources.files('maple_sim') / 'missions' / f'{name_or_path}.yaml'
        return f'maple_sim/missions/{name_or_path}.yaml', resource.read_text(encoding='utf-8')
    return name_or_path, read_text_file(Path(name_or_path))


def with_duration(source: str, text: str, duration_s: float | None, mission: Mission
                  ) -> tuple[str, Mission]:
    """Return the mission's YAML and value, shortened to `duration_s` when given.

    Raises:
        DeployError: on a duration that is not a positive whole number of control steps no
            longer than the mission's.
    """
    if duration_s is None:
        return text, mission
    steps = round(duration_s / CONTROL_PERIOD_S)
    if not (0 < duration_s <= mission.duration_s and abs(steps * CONTROL_PERIOD_S - duration_s)
            < 1e-9):
        raise DeployError(f'--duration: {duration_s:g} s must be a positive multiple of '
                          f"{CONTROL_PERIOD_S:g} s, at most the mission's "
                          f'{mission.duration_s:g} s')
    document = parse_yaml(text, source)
    document['duration_s'] = float(duration_s)
    shortened = yaml.safe_dump(document, sort_keys=False)
    return shortened, load_mission_text(shortened, source)


def load_mission_text(text: str, source: str) -> Mission:
    """Parse a mission's YAML text (checked as a mission file is)."""
    return parse_mission(parse_yaml(text, source), source, Path(source).stem)


def plan_trial(software: str, mission: str, robots: str, *, tracking: str = 'vrpn',
               marker_map: str | None = None, duration_s: float | None = None,
               record: Path | None = None, seed: int = 1, profile: str = 'automode',
               virtual_ground: bool = False) -> TrialPlan:
    """Check every input of a lab trial and return its plan.

    Raises:
        DeployError, MissionError, MarkerMapError, SoftwareError, InputError, SeedError: one
            line each, naming the option, file or field.
    """
    if tracking not in TRACKINGS:
        raise DeployError(f"--tracking: '{tracking}' is not one of {', '.join(TRACKINGS)}")
    if not 0 <= seed <= MAX_SEED:
        raise DeployError(f'--seed must be in [0, {MAX_SEED}], got {seed}')
    canonical = canonical_string(load_software(software))
    loaded = load_mission(mission)
    source, text = mission_text(mission)
    text, loaded = with_duration(source, text, duration_s, loaded)
    names = parse_robot_names(robots, loaded.num_robots)
    map_path = None
    if tracking == 'markers':
        if not marker_map:
            raise DeployError('--marker-map is required with --tracking markers')
        load_marker_map(marker_map, names)
        map_path = Path(marker_map)
    elif marker_map:
        raise DeployError('--marker-map goes with --tracking markers only')
    return TrialPlan(loaded, text, names, canonical, profile, seed, tracking, map_path,
                     virtual_ground, record)


def _ros_args(parameters: dict[str, object]) -> str:
    return ' '.join(f'-p {shlex.quote(f"{key}:={value}")}' for key, value in parameters.items())


def robot_commands(plan: TrialPlan, calibration: str = 'calibration') -> list[list[str]]:
    """Return, robot by robot, the commands its Pi-puck runs: the driver, bridge, controller.

    The driver is epuck_ros2's, started in the robot's driver namespace with its absolute
    topics remapped into it; the bridge and the controller are this suite's.
    """
    commands = []
    for robot, name in enumerate(plan.names):
        remaps = ' '.join(f'-r {mapping}' for mapping in driver_remappings(name))
        commands.append([
            f'ros2 run epuck_ros2_driver driver --ros-args -r __ns:={driver_namespace(name)} '
            f'{remaps}',
            'ros2 run maple_controller bridge --ros-args ' + _ros_args({
                'robot': robot, 'names': name, 'calibration': calibration,
                'ground_module': str(not plan.virtual_ground).lower()}),
            'ros2 run maple_controller controller --ros-args ' + _ros_args({
                'robot': robot, 'count': 1, 'robots': len(plan.names), 'seed': plan.seed,
                'profile': plan.profile, 'software': f'"{plan.software}"'}),  # a string
        ])
    return commands


def lab_nodes(plan: TrialPlan, mission_path: Path, recording: Path | None,
              live_view_port: int | None) -> list[NodeLaunch]:
    """Return the lab computer's processes, in the order they start.

    The tracker first (every score is heard), then the recorder and live view if asked, and
    the lab tracker last: it starts step 0 once every robot is seen and connected.
    """
    mission = str(mission_path)
    recorders = int(recording is not None)
    nodes = [NodeLaunch('tracker', 'maple_tracking', 'tracker', (
        ('mission', mission), ('exit_when_done', 'true'),
        ('listeners', 2 + recorders)))]  # deploy, the lab tracker, the recorder
    if recording is not None:
        nodes.append(NodeLaunch('recorder', 'maple_design', 'recorder', (
            ('output', str(recording)), ('robots', len(plan.names)), ('use_sim_time', 'true'),
            ('mission', mission), ('seed', plan.seed), ('software', f'"{plan.software}"'),
            ('profile', plan.profile))))
    if live_view_port is not None:
        nodes.append(NodeLaunch('live_view', 'maple_design', 'live_view',
                                (('port', live_view_port),)))
    lab = [('mission', mission), ('seed', plan.seed), ('robots', ','.join(plan.names)),
           ('tracking', plan.tracking), ('virtual_ground', str(plan.virtual_ground).lower())]
    if plan.marker_map is not None:
        lab.append(('marker_map', str(plan.marker_map)))
    nodes.append(NodeLaunch('lab_tracker', 'maple_tracking', 'lab_tracker', tuple(lab)))
    return nodes

