"""The paper's three studies as values: which designs each runs, at which scale.

The studies are described in docs/reference-model.md, "Studies", and docs/studies.md.

A study plan lists every design (method, mission, budget, seed) and the dummy designs whose
median is the figures' dotted line. Scales shrink the paper's numbers: `paper` is the paper's
(10 or 20 designs, 50k runs, budgets 0.5k to 200k), `reference` is what a 2-core machine
computes in about a day, committed design by design (5 designs per cell at 5k runs, Study 2 at
1k, 5k and 10k, 20 assessment seeds each), `tiny` runs in seconds on a one-second mission of
four robots, for tests. A budget below irace 3.5's minimum for its default number of
iterations is raced with the most iterations the budget allows (irace's `nbIterations`, as the
reference pipeline sets it); a budget no iteration count admits is kept in the plan as a
skipped cell with the reason, so the report says so instead of silently dropping it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import enum
from types import MappingProxyType

from maple_design.design.design_run import check_design_budget
from maple_design.episodes.missions import cached_mission
from maple_design.methods.methods import method_by_name
from maple_design.race.budget import BudgetError, iteration_count
from maple_sim.arena.mission import shipped_missions

SIMULATION = 'simulation'
PSEUDO_REALITY = 'pseudo-reality'
"""The two environments a design's best is assessed in (pseudo-reality: Study 1 only)."""

PSEUDO_REALITY_MODEL = 'pseudo-reality'
"""The shipped robot model (maple_sim/robot_models/) Study 1 assesses in."""

MISSIONS = ('foraging', 'aggregation')
STUDY1_METHODS = ('maple', 'chocolate', 'evostick')
STUDY2_METHODS = ('maple', 'chocolate')
STUDY3_METHODS = ('maple', 'maple-icfn', 'maple-nd', 'maple-fl', 'maple-cacc', 'maple-sp')
PAPER_STUDY2_BUDGETS = (500, 1000, 5000, 10000, 50000, 200000)
PAPER_BUDGET = 50000
PAPER_DUMMY_BUDGET = 1000
FIRST_DESIGN_SEED = 1
"""Design k (k = 0, 1, ...) of a cell runs with seed FIRST_DESIGN_SEED + k."""


class PlanError(ValueError):
    """An unknown study, scale or mission; names the known ones."""


@enum.unique
class Scale(enum.Enum):
    """How much of the paper a study runs."""

    PAPER = 'paper'
    REFERENCE = 'reference'
    TINY = 'tiny'


@dataclass(frozen=True)
class ScaleSettings:
    """The numbers a scale runs with.

    Attributes:
        study1_designs: designs per (method, mission) cell of Study 1 (the paper's 10).
        designs: designs per cell of Studies 2 and 3 (the paper's 20).
        study1_budget: Study 1's design budget (the paper's 50k).
        study2_budgets: (paper budget, budget run at this scale) pairs of Study 2.
        study3_budget: Study 3's design budget (the paper's 50k).
        dummy_budget: the dummies' budget (the paper's 1k).
        assessment_runs: fresh runs each design's best is assessed on, per environment.
        pooled: whether a box holds every assessment run of its designs (tiny: some power
            with one design per cell) or one point per design, the mean of its runs (the
            statistical unit is the design, as in the paper's figures).
        mission_duration_s: the missions' duration, or None for the shipped 120 s.
        mission_robots: the swarm size, or None for the shipped 20.
    """

    study1_designs: int
    designs: int
    study1_budget: int
    study2_budgets: tuple[tuple[int, int], ...]
    study3_budget: int
    dummy_budget: int
    assessment_runs: int
    pooled: bool = True
    mission_duration_s: float | None = None
    mission_robots: int | None = None


SCALES = MappingProxyType({
    Scale.PAPER: ScaleSettings(10, 20, PAPER_BUDGET, tuple((b, b) for b in PAPER_STUDY2_BUDGETS),
                               PAPER_BUDGET, PAPER_DUMMY_BUDGET, 1, pooled=False),
    Scale.REFERENCE: ScaleSettings(5, 5, 5000, ((1000, 1000), (5000, 5000), (10000, 10000)),
                                   5000, PAPER_DUMMY_BUDGET, 20, pooled=False),
    Scale.TINY: ScaleSettings(1, 1, 1400, ((5000, 1400), (50000, 1500)), 1010, 100, 8,
                              mission_duration_s=1.0, mission_robots=4),
})
"""What each scale runs; `reference` is sized from measured throughput (docs/studies.md)."""


@dataclass(frozen=True)
class DesignPlan:
    """One design of a study (its unit: `studies.units.unit_of`).

    Attributes:
        method: the design method.
        mission: the mission name ('foraging', 'aggregation').
        budget: simulation runs (the scale's).
        paper_budget: the budget of the paper's cell this design stands for.
        seed: the design's seed.
        iterations: irace's nbIterations when the budget needs fewer than the default, or
            None (the default).
        skipped: why the design cannot run (a budget below the method's minimum), or ''.
    """

    method: str
    mission: str
    budget: int
    paper_budget: int
    seed: int
    iterations: int | None = None
    skipped: str = ''



@dataclass(frozen=True)
class StudyPlan:
    """Everything a study runs.

    Attributes:
        study: 1, 2 or 3.
        scale: the scale.
        settings: the scale's numbers.
        missions: the missions, in figure order.
        methods: the methods, in figure order.
        designs: every design, dummies excluded.
        dummies: one dummy design per mission.
        environments: where the bests are assessed (SIMULATION, and PSEUDO_REALITY for 1).
    """

    study: int
    scale: Scale
    settings: ScaleSettings
    missions: tuple[str, ...]
    methods: tuple[str, ...]
    designs: tuple[DesignPlan, ...]
    dummies: tuple[DesignPlan, ...]
    environments: tuple[str, ...]

    @property
    def budgets(self) -> tuple[tuple[int, int], ...]:
        """(paper budget, run budget) pairs of the plan, in increasing order."""
        return tuple(sorted({(d.paper_budget, d.budget) for d in self.designs}))

    def runs(self) -> int:
        """Simulation runs the plan asks for: budgets plus assessments (skipped ones excluded)."""
        assess = self.settings.assessment_runs
        designed = sum(d.budget + assess * len(self.environments) for d in self.designs
                       if not d.skipped)
        return designed + sum(d.budget + assess * self.dummy_samples() for d in self.dummies
                              if not d.skipped)

    def dummy_samples(self) -> int:
        """Box points of a dummy: as many as the designs of a cell."""
        return self.settings.study1_designs if self.study == 1 else self.settings.designs


def parse_scale(name: str) -> Scale:
    """Return the scale called `name`.

    Raises:
        PlanError: naming the known scales.
    """
    for scale in Scale:
        if scale.value == name:
            return scale
    raise PlanError(f'unknown scale {name!r} (known: {", ".join(s.value for s in Scale)})')


def parse_study(value: str | int) -> int:
    """Return the study number 1, 2 or 3.

    Raises:
        PlanError: on anything else.
    """
    if str(value) not in ('1', '2', '3'):
        raise PlanError(f'unknown study {value!r} (known: 1, 2, 3)')
    return int(value)


def budget_fit(method: str, mission: str, budget: int) -> tuple[int | None, str]:
    """Return (iterations, problem) for designing with `method` and `budget` on `mission`.

    The iterations are None when irace's default number admits the budget, else the most
    iterations that do; the problem is why no number does, or ''.
    """
    design_method = method_by_name(method, objective_of(mission))
    space = design_method.space
    counts = [None] if space is None else [None, *range(iteration_count(space.num_variables)
                                                         - 1, 0, -1)]
    problem = ''
    for iterations in counts:
        try:
            check_design_budget(design_method, budget, iterations)
        except BudgetError as error:
            problem = problem or str(error)
            continue
        return iterations, ''
    return None, problem


def objective_of(mission: str) -> str:
    """Return the objective name of a shipped mission (which picks the dummy's variant).

    Raises:
        PlanError: naming the shipped missions, if `mission` is not one.
    """
    if mission not in shipped_missions():
        raise PlanError(f'unknown mission {mission[:40]!r} (studies run shipped missions: '
                        f'{", ".join(shipped_missions())})')
    return cached_mission(mission).objective.name


def _cells(study: int, settings: ScaleSettings) -> tuple[tuple[str, ...], list[tuple[int, int]],
                                                         int]:
    """Return the methods, (paper budget, budget) pairs and designs per cell of `study`."""
    if study == 1:
        return STUDY1_METHODS, [(PAPER_BUDGET, settings.study1_budget)], settings.study1_designs
    if study == 2:
        return STUDY2_METHODS, list(settings.study2_budgets), settings.designs
    return STUDY3_METHODS, [(PAPER_BUDGET, settings.study3_budget)], settings.designs


def study_plan(study: int, scale: Scale, missions: Sequence[str] = MISSIONS) -> StudyPlan:
    """Return the plan of `study` at `scale` on `missions` (every design and the dummies).

    Raises:
        PlanError: on an unknown study, an empty mission list or an unknown mission.
    """
    study = parse_study(study)
    if not missions:
        raise PlanError('a study needs at least one mission')
    if len(set(missions)) != len(missions):
        repeated = next(m for m in missions if missions.count(m) > 1)
        raise PlanError(f'mission {repeated[:40]!r} is given twice')
    settings = SCALES[scale]
    methods, budgets, count = _cells(study, settings)
    designs = tuple(
        DesignPlan(method, mission, budget, paper_budget, FIRST_DESIGN_SEED + k,
                   *budget_fit(method, mission, budget))
        for mission in missions for paper_budget, budget in budgets for method in methods
        for k in range(count))
    dummies = tuple(DesignPlan('dummy', mission, settings.dummy_budget, PAPER_DUMMY_BUDGET,
                               FIRST_DESIGN_SEED,
                               *budget_fit('dummy', mission, settings.dummy_budget))
                    for mission in missions)
    environments = (SIMULATION, PSEUDO_REALITY) if study == 1 else (SIMULATION,)
    return StudyPlan(study, scale, settings, tuple(missions), methods, designs, dummies,
                     environments)
