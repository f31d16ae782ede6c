"""The registry of mission objectives: an objective name in a mission file -> its implementation.

`objective_for(mission)` builds the objective a mission names, checking its parameters; a
mission naming an unknown objective, or giving a parameter of the wrong kind, is an error that
names the mission file, the parameter and what was expected.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Callable

from maple_sim.arena.geometry import Disc, HalfPlane, Polygon, Region
from maple_sim.arena.mission import Mission
from maple_tracking.objectives.aggregation import Aggregation
from maple_tracking.objectives.base import Objective, ObjectiveError, ObjectiveState
from maple_tracking.objectives.foraging import Foraging

# The objectives' classes stay in their modules: users build an objective from its mission.
__all__ = ['Objective', 'objective_for', 'ObjectiveError', 'ObjectiveState', 'REGISTRY']

_REGION_TYPES = (Disc, HalfPlane, Polygon)


def _regions(mission: Mission, name: str) -> tuple[Region, ...]:
    value = _param(mission, name)
    if isinstance(value, _REGION_TYPES):
        return (value,)
    if isinstance(value, tuple) and value and all(isinstance(v, _REGION_TYPES) for v in value):
        return value
    raise ObjectiveError(f'{mission.source}: objective.params.{name}: expected a region or a '
                         f'list of regions, got {value!r}')


def _region(mission: Mission, name: str) -> Region:
    regions = _regions(mission, name)
    if len(regions) != 1:
        raise ObjectiveError(f'{mission.source}: objective.params.{name}: expected one region, '
                             f'got {len(regions)}')
    return regions[0]


def _param(mission: Mission, name: str) -> object:
    known = [key for key, _ in mission.objective.params]
    if name not in known:
        raise ObjectiveError(f'{mission.source}: objective.params: {mission.objective.name} '
                             f'needs {name!r}, the file gives {known}')
    return mission.objective.param(name)


def _check_no_extra(mission: Mission, needed: tuple[str, ...]) -> None:
    extra = [key for key, _ in mission.objective.params if key not in needed]
    if extra:
        raise ObjectiveError(f'{mission.source}: objective.params: unknown {extra} for '
                             f'{mission.objective.name} (it takes {list(needed)})')


def _aggregation(mission: Mission) -> Objective:
    _check_no_extra(mission, ('spots',))
    return Aggregation(spots=_regions(mission, 'spots'))


def _foraging(mission: Mission) -> Objective:
    _check_no_extra(mission, ('sources', 'nest'))
    return Foraging(sources=_regions(mission, 'sources'), nest=_region(mission, 'nest'))


REGISTRY: MappingProxyType[str, Callable[[Mission], Objective]] = MappingProxyType({
    'aggregation': _aggregation,
    'foraging': _foraging,
})
"""Objective name -> builder from a mission."""


def objective_for(mission: Mission) -> Objective:
    """Return the objective `mission` names, built from its parameters.

    Raises:
        ObjectiveError: on an unknown objective name or a missing, unknown or ill-typed
            parameter, naming the mission file and the field.
    """
    builder = REGISTRY.get(mission.objective.name)
    if builder is None:
        raise ObjectiveError(f'{mission.source}: objective.name: unknown objective '
                             f'{mission.objective.name!r} (known: {", ".join(sorted(REGISTRY))})')
    return builder(mission)
