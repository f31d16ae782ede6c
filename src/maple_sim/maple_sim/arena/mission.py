"""Missions as values, and their strict loading from YAML files.

The shipped missions are described in docs/reference-model.md, "Missions".

A mission file holds everything that makes one mission differ from another: the arena, the
floor regions, the lights, the swarm and where it starts, the duration and the objective.
Every length is in metres, the duration in seconds. `load_mission('foraging')` loads a file
shipped in `maple_sim/missions/`; `load_mission('path/to/my.yaml')` loads a user's file.
"""

from __future__ import annotations

from dataclasses import dataclass
import importlib.resources
import math
import os
from pathlib import Path

from maple_controller.reference_model import CONTROL_PERIOD_S
from maple_controller.user_input import InputError, read_text_file
from maple_sim.arena.floor import Floor, FloorColour, FloorRegion
from maple_sim.arena.geometry import Arena, Disc, GeometryError, HalfPlane, Polygon, Region
from maple_sim.arena.mission_yaml import Field, MissionError, parse_yaml
from maple_sim.physics.epuck import EPUCK_RADIUS_M
from maple_sim.robot_model import read_robot_model, REFERENCE_MODEL, RobotModel

__all__ = ['Light', 'load_mission', 'Mission', 'MissionError', 'Objective', 'parse_mission',
           'shipped_missions']

MAX_ROBOTS = 1000
"""The largest swarm a mission may hold (the paper's have 20; the swarm-size bench 80)."""

MAX_SIDES = 64
"""The most sides of the arena's regular polygon (the paper's arena is a dodecagon)."""

MAX_DURATION_S = 3600.0
"""The longest episode a mission may ask for (the paper's last 120 s)."""

MAX_PLACEMENT_COVERAGE = 0.4
"""Largest fraction of the placement disc the robots' bodies may cover.

Random sequential placement jams at a coverage of about 0.547 (Feder 1980); staying well
below it keeps the rejection scheme of `maple_sim.placement` short."""

_DURATION_TOLERANCE = 1e-9  # relative slack when checking a whole number of control steps
_SHAPE_NAMES = ('disc', 'half_plane', 'polygon')
_SHAPE_KEYS = ('center', 'radius', 'point', 'normal', 'vertices')
_COLOUR_NAMES = tuple(colour.name.lower() for colour in FloorColour)

ObjectiveParam = float | Region | tuple[Region, ...]
"""An objective parameter: a number, a region, or a list of regions."""


@dataclass(frozen=True)
class Light:
    """A light source above the arena.

    Attributes:
        position_m: (x, y, z) of the light, metres; it may lie outside the walls.
        intensity: the reference's light intensity (> 0; the foraging light is 5).
    """

    position_m: tuple[float, float, float]
    intensity: float


@dataclass(frozen=True)
class Objective:
    """What the swarm is scored on: an objective name and its parameters.

    Which names exist and which parameters each needs is the tracker's registry
    (`maple_tracking.objectives`), which checks every shipped mission.

    Attributes:
        name: the objective, e.g. 'aggregation' or 'foraging'.
        params: (name, value) pairs in file order.
    """

    name: str
    params: tuple[tuple[str, ObjectiveParam], ...]

    def param(self, name: str) -> ObjectiveParam:
        """Return the parameter called `name`.

        Raises:
            KeyError: naming the objective and its parameters, if there is none.
        """
        for key, value in self.params:
            if key == name:
                return value
        raise KeyError(f'objective {self.name!r} has no parameter {name!r}; '
                       f'it has {[key for key, _ in self.params]}')


@dataclass(frozen=True)
class Mission:
    """One mission, as loaded and checked from its file.

    Attributes:
        name: the mission's name (its file name without `.yaml`).
        source: the file it was loaded from (for messages and run records).
        description: one line for humans.
        arena: the walls.
        floor: the floor colours.
        lights: the light sources (none for aggregation).
        num_robots: the swarm size N.
        placement_disc: robots start uniformly in this disc (centres), facing anywhere.
        duration_s: episode length, a whole number of control steps.
        objective: what the swarm is scored on.
        robot_model: the simulated robot (RM1.1 unless the file's `robot_model` names another).
    """

    name: str
    source: str
    description: str
    arena: Arena
    floor: Floor
    lights: tuple[Light, ...]
    num_robots: int
    placement_disc: Disc
    duration_s: float
    objective: Objective
    robot_model: RobotModel = REFERENCE_MODEL

    @property
    def duration_steps(self) -> int:
        """The episode length in control steps (1200 for 120 s)."""
        return round(self.duration_s / CONTROL_PERIOD_S)


def shipped_missions() -> tuple[str, ...]:
    """Return the names of the missions shipped in `maple_sim/missions/`, sorted."""
    folder = importlib.resources.files('maple_sim') / 'missions'
    return tuple(sorted(
        entry.name[:-len('.yaml')] for entry in folder.iterdir() if entry.name.endswith('.yaml')))


def load_mission(name_or_path: str | os.PathLike[str]) -> Mission:
    """Load a shipped mission by name, or a user's mission file by path.

    A string without a path separator and without a `.yaml`/`.yml` suffix is a name.

    Args:
        name_or_path: e.g. 'foraging', or 'my_missions/spread.yaml'.

    Returns:
        The checked mission.

    Raises:
        MissionError: naming the file, the field and what was expected.
    """
    text = os.fspath(name_or_path)
    if isinstance(name_or_path, os.PathLike) or os.sep in text or '/' in text or \
            text.endswith(('.yaml', '.yml')):
        path = Path(text)
        try:
            content = read_text_file(path)
        except InputError as error:
            raise MissionError(str(path), '', error.problem) from None
        return parse_mission(parse_yaml(content, str(path)), str(path), path.stem)
    if text not in shipped_missions():
        raise MissionError(text, '', f'no such shipped mission; known: {list(shipped_missions())}'
                           ' (or give a path to a .yaml file)')
    resource = importlib.resources.files('maple_sim') / 'missions' / f'{text}.yaml'
    source = f'maple_sim/missions/{text}.yaml'
    return parse_mission(parse_yaml(resource.read_text(encoding='utf-8'), source), source, text)


def parse_mission(document: object, source: str, name: str) -> Mission:
    """Build a Mission from a parsed YAML document, checking every field.

    Args:
        document: the YAML document (a mapping).
        source: where it came from, for error messages.
        name: the mission's name.

    Returns:
        The checked mission.

    Raises:
        MissionError: naming `source`, the field and what was expected.
    """
    fields = Field(document, '', source).mapping(
        ('arena', 'floor', 'lights', 'robots', 'duration_s', 'objective'),
        ('description', 'robot_model'))
    arena = _read_arena(fields['arena'])
    num_robots, placement_disc = _read_robots(fields['robots'], arena)
    description = fields['description'].string() if 'description' in fields else ''
    return Mission(
        name=name, source=source, description=description, arena=arena,
        floor=_read_floor(fields['floor'], arena),
        lights=tuple(_read_light(item) for item in fields['lights'].sequence()),
        num_robots=num_robots, placement_disc=placement_disc,
        duration_s=_read_duration(fields['duration_s']),
        objective=_read_objective(fields['objective'], arena),
        robot_model=read_robot_model(fields['robot_model']) if 'robot_model' in fields
        else REFERENCE_MODEL)


def _read_arena(field: Field) -> Arena:
    entries = field.mapping(('sides', 'side_length', 'wall_thickness'))
    sides = entries['sides'].integer(3, MAX_SIDES)
    side_length = entries['side_length'].number(0.0, strict=True)
    thickness = entries['wall_thickness'].number(0.0)
    try:
        return Arena(sides, side_length, thickness)
    except GeometryError as error:
        raise entries['wall_thickness'].error(str(error)) from None


def _read_floor(field: Field, arena: Arena) -> Floor:
    entries = field.mapping(('default', 'regions'))
    default = FloorColour[entries['default'].choice(_COLOUR_NAMES).upper()]
    regions = []
    for item in entries['regions'].sequence():
        shape, region_fields = _read_region(item, arena, extra=('color',))
        if 'color' not in region_fields:
            raise item.child('color', None).error('missing (required)')
        colour = FloorColour[region_fields['color'].choice(_COLOUR_NAMES).upper()]
        regions.append(FloorRegion(shape, colour))
    return Floor(default, tuple(regions))


def _read_region(field: Field, arena: Arena, extra: tuple[str, ...] = ()
                 ) -> tuple[Region, dict[str, Field]]:
    """Read a region `{shape: disc|half_plane|polygon, ...}` that must belong to the arena."""
    kind = field.mapping(('shape',), _SHAPE_KEYS + extra)['shape'].choice(_SHAPE_NAMES)
    keys = {'disc': ('center', 'radius'), 'half_plane': ('point', 'normal'),
            'polygon': ('vertices',)}[kind]
    entries = field.mapping(('shape', *keys), extra)
    region = _build_region(kind, entries)
    if not arena.boundary.holds(region):
        raise field.error(f'the {kind} lies outside the arena (a {arena.sides}-gon of apothem '
                          f'{arena.boundary.apothem_m:.3f} m; discs and polygons must lie '
                          'inside it, a half-plane must cover part of it)')
    return region, entries


def _build_region(kind: str, entries: dict[str, Field]) -> Region:
    if kind == 'disc':
        radius = entries['radius'].number(0.0, strict=True)
        return Disc(_pair(entries['center']), radius)
    if kind == 'half_plane':
        normal = _pair(entries['normal'])
        if normal == (0.0, 0.0):
            raise entries['normal'].error('expected a non-zero direction [x, y]')
        return HalfPlane(_pair(entries['point']), normal)
    vertices = entries['vertices']
    try:
        return Polygon(tuple(_pair(item) for item in vertices.sequence()))
    except GeometryError as error:
        raise vertices.error(str(error)) from None


def _pair(field: Field) -> tuple[float, float]:
    x, y = field.numbers(2)
    return x, y


def _read_light(field: Field) -> Light:
    entries = field.mapping(('position', 'intensity'))
    x, y, z = entries['position'].numbers(3)
    if z < 0.0:
        raise entries['position'].error(f'expected a height z >= 0 (above the floor), got {z:g}')
    return Light((x, y, z), entries['intensity'].number(0.0, strict=True))


def _read_robots(field: Field, arena: Arena) -> tuple[int, Disc]:
    entries = field.mapping(('count', 'placement_disc'))
    count = entries['count'].integer(1, MAX_ROBOTS)
    disc_field = entries['placement_disc']
    disc_entries = disc_field.mapping(('center', 'radius'))
    radius = disc_entries['radius'].number(0.0, strict=True)
    disc = Disc(_pair(disc_entries['center']), radius)
    if not arena.inner_boundary.holds(disc):
        raise disc_field.error('the placement disc must lie inside the walls (apothem '
                               f'{arena.inner_boundary.apothem_m:.4f} m to their inner faces)')
    fit = math.floor(MAX_PLACEMENT_COVERAGE * (radius / EPUCK_RADIUS_M) ** 2)
    if count > fit:
        raise entries['count'].error(
            f'{count} robots of radius {EPUCK_RADIUS_M} m do not fit in a placement disc of '
            f'radius {radius:g} m; expected at most {fit}')
    return count, disc


def _read_duration(field: Field) -> float:
    duration = field.bounded_number(MAX_DURATION_S)
    steps = duration / CONTROL_PERIOD_S
    if steps < 1.0 or abs(steps - round(steps)) > _DURATION_TOLERANCE * steps:
        raise field.error(f'expected a whole number of {CONTROL_PERIOD_S} s control steps, '
                          f'got {duration:g} s')
    return duration


def _read_objective(field: Field, arena: Arena) -> Objective:
    entries = field.mapping(('name', 'params'))
    name = entries['name'].string()
    params_field = entries['params']
    if not isinstance(params_field.value, dict):
        raise params_field.error('expected a mapping from parameter names to values')
    params = []
    for key, value in params_field.value.items():
        param = params_field.child(str(key), value)
        if not isinstance(key, str):
            raise param.error('expected a parameter name (a string)')
        params.append((key, _read_param(param, arena)))
    return Objective(name, tuple(params))


def _read_param(field: Field, arena: Arena) -> ObjectiveParam:
    if isinstance(field.value, dict):
        return _read_region(field, arena)[0]
    if isinstance(field.value, list) and field.value:
        return tuple(_read_region(item, arena)[0] for item in field.sequence())
    if isinstance(field.value, int | float) and not isinstance(field.value, bool):
        return field.number()
    raise field.error('expected a number, a region or a non-empty list of regions')
