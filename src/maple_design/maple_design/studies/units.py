"""A study's designs as units of work, each keyed by (method, mission, budget, seed).

A unit is one design run and the assessment of its best. The key is what makes two studies'
designs the same one (Study 1's Maple at 5k runs is Study 2's and Study 3's too), so a unit
is computed once however many studies list it. Every designed unit's best is assessed in
simulation and in pseudo-reality on the same fresh seeds whichever study asks for it, so its
record serves them all; a dummy is assessed in simulation on as many seeds as a cell's
designs have together.

<work>/missions/            the mission files the units play (scaled, pseudo-reality)
<work>/designs/<unit>/      a race run folder per unit (its journal resumes it)
<work>/designs/<unit>/pseudo-reality/journal.sqlite    its best, played in pseudo-reality
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
import importlib.resources
from pathlib import Path
from types import MappingProxyType

from maple_design.design.run_folder import RunConfig
from maple_design.studies.claims import DUMMY
from maple_design.studies.plans import (
    DesignPlan,
    PlanError,
    PSEUDO_REALITY,
    PSEUDO_REALITY_MODEL,
    SIMULATION,
    StudyPlan,
)

PROFILE = 'automode'
"""Maple and Chocolate use the same module profile in every comparison."""
DESIGNS_FOLDER = 'designs'
MISSIONS_FOLDER = 'missions'


@dataclass(frozen=True, order=True)
class UnitKey:
    """What identifies a design across studies."""

    method: str
    mission: str
    budget: int
    seed: int

    @property
    def name(self) -> str:
        """The unit's file and folder name: <method>-<mission>-<budget>-seed<seed>."""
        return f'{self.method}-{self.mission}-{self.budget}-seed{self.seed}'


@dataclass(frozen=True)
class DesignUnit:
    """One design run and its assessment.

    Attributes:
        key: the unit's key.
        iterations: irace's nbIterations when the budget needs fewer than the default, or None.
        assessment: fresh seeds the best is played on, per environment, in environment order.
    """

    key: UnitKey
    iterations: int | None
    assessment: Mapping[str, int]

    @property
    def runs(self) -> int:
        """Simulation runs of the unit: its budget and its assessment."""
        return self.key.budget + sum(self.assessment.values())


def unit_of(plan: StudyPlan, design: DesignPlan) -> DesignUnit:
    """Return the unit that computes `design` of `plan`."""
    key = UnitKey(design.method, design.mission, design.budget, design.seed)
    runs = plan.settings.assessment_runs
    if design.method == DUMMY:
        assessment = {SIMULATION: runs * plan.dummy_samples()}
    else:
        assessment = {SIMULATION: runs, PSEUDO_REALITY: runs}
    return DesignUnit(key, design.iterations, MappingProxyType(assessment))


def study_units(plan: StudyPlan) -> list[DesignUnit]:
    """Return the plan's runnable units: dummies first, then seed by seed across the cells.

    Seed-major order means a study cut short holds about as many designs in every cell.
    """
    designs = sorted((d for d in plan.designs if not d.skipped), key=lambda d: d.seed)
    return [unit_of(plan, d) for d in (*plan.dummies, *designs) if not d.skipped]


def campaign_units(plans: Sequence[StudyPlan]) -> list[DesignUnit]:
    """Return the units of every plan, each once: dummies first, then seed by seed.

    Raises:
        PlanError: if two plans list one unit with different assessments.
    """
    merged: dict[UnitKey, DesignUnit] = {}
    listed = [unit for plan in plans for unit in study_units(plan)]
    order = {unit.key: index for index, unit in reversed(list(enumerate(listed)))}
    for unit in sorted(listed, key=lambda u: (u.key.method != DUMMY, u.key.seed,
                                               order[u.key])):
        if merged.setdefault(unit.key, unit) != unit:
            raise PlanError(f'unit {unit.key.name} is planned with different assessments')
    return list(merged.values())


def mission_text(plan: StudyPlan, mission: str, environment: str) -> str:
    """Return the mission file a unit plays: shipped, maybe scaled down, maybe pseudo-reality."""
    text = (importlib.resources.files('maple_sim') / 'missions' / f'{mission}.yaml').read_text()
    settings = plan.settings
    if settings.mission_duration_s is not None:
        text = text.replace('\nduration_s: 120\n',
                            f'\nduration_s: {settings.mission_duration_s:g}\n')
    if settings.mission_robots is not None:
        text = text.replace('\n  count: 20\n', f'\n  count: {settings.mission_robots}\n')
    if environment == PSEUDO_REALITY:
        text += f'robot_model: {PSEUDO_REALITY_MODEL}\n'
    return text


def mission_file(plan: StudyPlan, work: Path, mission: str, environment: str) -> str:
    """Return the mission to give a run: the shipped name, or a file written under `work`."""
    settings = plan.settings
    if environment == SIMULATION and settings.mission_duration_s is None and \
            settings.mission_robots is None:
        return mission
    suffix = '' if environment == SIMULATION else f'-{environment}'
    path = work / MISSIONS_FOLDER / f'{mission}{suffix}.yaml'
    text = mission_text(plan, mission, environment)
    if not path.is_file() or path.read_text() != text:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return str(path.resolve())


def unit_config(plan: StudyPlan, work: Path, unit: DesignUnit, environment: str) -> RunConfig:
    """Return the race configuration whose journal holds the unit's runs in `environment`.

    In simulation it is the design run's own (its post-evaluation is the assessment); in
    pseudo-reality only the mission differs, so its journal names the same design.
    """
    key = unit.key
    return RunConfig(key.method, mission_file(plan, work, key.mission, environment), key.budget,
                     key.seed, PROFILE, post_eval=unit.assessment[environment], record_count=0,
                     iterations=unit.iterations)


def unit_folder(work: Path, key: UnitKey) -> Path:
    """Return the run folder of the unit `key` under the work folder."""
    return work / DESIGNS_FOLDER / key.name
