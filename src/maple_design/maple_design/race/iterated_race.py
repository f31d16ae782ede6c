"""The outer loop of Iterated F-race (irace 3.5 `irace`): iterations, elites, model, budget.

As irace 3.5 iterates (docs/reference-model.md, "The race"). Each iteration j: stop rules
(budget left, fixed iteration count, N_j <= N_min, nothing new to race, first test
unaffordable), B_j from what is left, N_j with the 1024 cap, sampling (uniform first, then from
the updated model, re-sampled after a soft restart), one elitist race, and the new elites: the
best min(alive, N_min) distinct configurations. Past the planned N_iter the loop goes on while
budget lasts (N_iter := j). The answer is the first elite of the last race. Deterministic for a
given run seed.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
import enum
from types import MappingProxyType

from maple_design.race import budget as formulas
from maple_design.race.candidates import Candidate, Task
from maple_design.race.instances import generate_tasks, shuffled
from maple_design.race.parameter_space import Configuration, ParameterSpace
from maple_design.race.race import Evaluate, Evaluation, Foresee, RaceResult, RaceStop, run_race
from maple_design.race.sampling import sample_from_model, sample_uniform, similar_candidates
from maple_design.race.sampling_model import (
    initialise_model,
    restart_model,
    SamplingModel,
    update_model,
    UpdateContext,
)
from maple_design.race.settings import Settings


@enum.unique
class RunStop(enum.Enum):
    """Why the outer loop ended (checked in this order at the top of each iteration)."""

    BUDGET_EXHAUSTED = 'no budget left'
    ITERATION_LIMIT = 'the fixed number of iterations is done'
    TOO_FEW_CANDIDATES = 'not enough budget to race more than the minimum survivors'
    NOTHING_NEW = 'not enough budget to race new configurations'
    FIRST_TEST_UNAFFORDABLE = 'not enough budget to take every configuration to the first test'


@dataclass(frozen=True)
class IterationRecord:
    """One iteration, for the race log.

    Attributes:
        iteration: j. num_iterations: N_iter at that time. budget: B_j. num_candidates: N_j.
        num_new: configurations sampled. soft_restart: whether the model was restarted.
        used: runs of the race. race_stop: why the race ended. elites: ids, best first.
    """

    iteration: int
    num_iterations: int
    budget: int
    num_candidates: int
    num_new: int
    soft_restart: bool
    used: int
    race_stop: RaceStop
    elites: tuple[int, ...]


@dataclass(frozen=True)
class IteratedRaceResult:
    """The outcome of a run.

    Attributes:
        best: the first elite of the last race. elites: all final elites, best first.
        candidates: every candidate sampled, by id. iterations: one record per race.
        evaluations: every target run requested, in order. used: total runs (<= budget).
        stop: why the run ended. tasks: the run's task list.
    """

    best: Candidate
    elites: tuple[Candidate, ...]
    candidates: Mapping[int, Candidate]
    iterations: tuple[IterationRecord, ...]
    evaluations: tuple[Evaluation, ...]
    used: int
    stop: RunStop
    tasks: tuple[Task, ...]


@dataclass(frozen=True)
class _Plan:
    """The run's fixed quantities."""

    space: ParameterSpace
    settings: Settings
    seed: int
    tasks: tuple[Task, ...]
    min_survivors: int
    mu: int


@dataclass
class _Run:
    """The mutable state of one run, local to `iterated_race`."""

    num_iterations: int
    remaining: int
    iteration: int = 1
    elites: tuple[Candidate, ...] = ()
    model: SamplingModel | None = None
    results: Mapping[tuple[int, int], float] = field(default_factory=dict)
    seen: list[Task] = field(default_factory=list)
    next_id: int = 1
    rejected: set[Configuration] = field(default_factory=set)
    candidates: dict[int, Candidate] = field(default_factory=dict)
    evaluations: list[Evaluation] = field(default_factory=list)
    records: list[IterationRecord] = field(default_factory=list)


def _plan(space: ParameterSpace, settings: Settings, seed: int, num_instances: int | None,
          tasks: Sequence[Task] | None) -> tuple[_Plan, int]:
    d = space.num_variables
    survivors = settings.min_survivors or formulas.survivor_threshold(d)
    iterations = settings.num_iterations or formulas.iteration_count(d)
    mu = formulas.effective_mu(settings.mu, settings.first_test)
    check_race_budget(space, settings)
    if tasks is None:
        if num_instances is None:
            raise ValueError('give num_instances or tasks')
        tasks = generate_tasks(num_instances, formulas.task_count(
            settings.max_experiments, survivors), seed, settings.sample_instances)
    return _Plan(space, settings, seed, tuple(tasks), survivors, mu), iterations


def check_race_budget(space: ParameterSpace, settings: Settings) -> None:
    """Raise unless the budget reaches irace's minimum for `space` and `settings`.

    Raises:
        BudgetError: stating the minimum.
    """
    d = space.num_variables
    formulas.check_budget(settings.max_experiments, formulas.minimum_budget(
        d, formulas.effective_mu(settings.mu, settings.first_test), settings.each_test,
        settings.elitist_new_instances, settings.elitist,
        settings.num_iterations or formulas.iteration_count(d),
        settings.min_survivors or formulas.survivor_threshold(d)))


def _candidate_count(plan: _Plan, run: _Run, iteration_budget: int) -> int:
    s = plan.settings
    return formulas.candidate_count(
        iteration_budget, run.iteration, plan.mu, s.each_test, len(run.elites), len(run.seen),
        s.elitist_new_instances, s.elitist, s.max_configurations)


def _stop_rule(plan: _Plan, run: _Run) -> tuple[RunStop | None, int, int]:
    """(stop or None, B_j, N_j) at the top of iteration j; may extend N_iter."""
    if run.remaining <= 0:
        return RunStop.BUDGET_EXHAUSTED, 0, 0
    if run.iteration > run.num_iterations:
        if plan.settings.num_iterations is not None:
            return RunStop.ITERATION_LIMIT, 0, 0
        run.num_iterations = formulas.extended_iteration_count(run.num_iterations, run.iteration)
    iteration_budget = formulas.iteration_budget(run.remaining, run.num_iterations, run.iteration)
    count = _candidate_count(plan, run, iteration_budget)
    if count <= plan.min_survivors:
        return RunStop.TOO_FEW_CANDIDATES, iteration_budget, count
    if run.iteration > 1 and count <= len(run.elites):
        return RunStop.NOTHING_NEW, iteration_budget, count
    if not formulas.first_test_affordable(count, len(run.elites), plan.mu,
                                          plan.settings.elitist_new_instances, iteration_budget,
                                          plan.settings.elitist):
        return RunStop.FIRST_TEST_UNAFFORDABLE, iteration_budget, count
    return None, iteration_budget, count


def _sample(plan: _Plan, run: _Run, num_new: int) -> tuple[tuple[Candidate, ...], bool]:
    """The new candidates of iteration j and whether a soft restart happened."""
    space, j = plan.space, run.iteration
    if j == 1:
        return sample_uniform(space, num_new, run.next_id, plan.seed, j, run.rejected), False
    if run.model is None:
        run.model = initialise_model(space, run.elites)
    context = UpdateContext(j, run.num_iterations, num_new, space.num_variables,
                            plan.settings.elitist)
    run.model = update_model(space, run.model, run.elites, context)
    new = sample_from_model(space, run.model, run.elites, num_new, run.next_id, plan.seed, j,
                            run.rejected)
    if not plan.settings.soft_restart:
        return new, False
    threshold = plan.settings.restart_threshold(space.digits)
    similar = similar_candidates(space, run.elites + new, threshold)
    if not similar:
        return new, False
    ids = {c.id if c.id in run.model.entries else c.parent for c in similar}
    run.model = restart_model(space, run.model, ids, num_new)
    return sample_from_model(space, run.model, run.elites, num_new, run.next_id, plan.seed, j,
                             run.rejected, round_index=1), True


def _race_tasks(plan: _Plan, run: _Run) -> tuple[Task, ...]:
    """New tasks first (T_new), then the seen ones (shuffled), then further unseen ones."""
    seen = {t.index for t in run.seen}
    unseen = tuple(t for t in plan.tasks if t.index not in seen)
    if run.iteration == 1 or not plan.settings.elitist:
        return unseen
    new = plan.settings.elitist_new_instances
    old = tuple(run.seen)
    if plan.settings.sample_instances:
        old = shuffled(old, plan.seed, run.iteration)
    return unseen[:new] + old + unseen[new:]


def _extract_elites(ranked: Sequence[Candidate], count: int) -> tuple[Candidate, ...]:
    """The best `count` distinct configurations (exact duplicates removed, best kept)."""
    elites: list[Candidate] = []
    for candidate in ranked:
        if all(candidate.configuration != e.configuration for e in elites):
            elites.append(candidate)
    return tuple(elites[:count])


def _record(plan: _Plan, run: _Run, race: RaceResult, race_tasks: Sequence[Task],
            sizes: tuple[int, int, int, bool]) -> None:
    iteration_budget, count, num_new, restarted = sizes
    seen = {t.index for t in run.seen}
    run.seen.extend(t for t in race_tasks[:race.tasks_visited] if t.index not in seen)
    run.results = race.results
    run.remaining -= race.used
    run.evaluations.extend(race.evaluations)
    run.rejected.update(c.configuration for c in race.rejected)
    run.elites = _extract_elites(race.ranked, plan.min_survivors)
    run.records.append(IterationRecord(
        run.iteration, run.num_iterations, iteration_budget, count, num_new, restarted,
        race.used, race.stop, tuple(e.id for e in run.elites)))
    run.iteration += 1


def _iterate(plan: _Plan, run: _Run, evaluate: Evaluate, foresee: Foresee | None
             ) -> RunStop | None:
    """One iteration; returns the stop reason instead when a stop rule fires."""
    stop, iteration_budget, count = _stop_rule(plan, run)
    if stop is not None:
        return stop
    num_new = count - len(run.elites)
    new, restarted = _sample(plan, run, num_new)
    run.next_id += num_new
    run.candidates.update((c.id, c) for c in new)
    race_tasks = _race_tasks(plan, run)
    race = run_race(run.elites + new, race_tasks, run.results, iteration_budget,
                    plan.min_survivors, plan.settings, evaluate, run.iteration, foresee)
    _record(plan, run, race, race_tasks, (iteration_budget, count, num_new, restarted))
    return None


def iterated_race(space: ParameterSpace, settings: Settings, evaluate: Evaluate, seed: int,
                  num_instances: int | None = None,
                  tasks: Sequence[Task] | None = None,
                  on_iteration: Callable[[IterationRecord, Candidate], None] | None = None,
                  foresee: Foresee | None = None) -> IteratedRaceResult:
    """Run Iterated F-race as irace 3.5 does.

    Args:
        space: the parameter space (d = its non-fixed parameters).
        settings: the scenario options (budget B = settings.max_experiments).
        evaluate: `evaluate(candidates, tasks)` -> (len(candidates), len(tasks)) float64 costs,
            minimised; every candidate of a call gets the same tasks.
        seed: the run seed: tasks, sampling and shuffles are keyed by it.
        num_instances: training-set size, to build the task list (irace 3.5
            `generateInstances`, ceil(B / N_min) tasks); or give `tasks`.
        tasks: the task list to use instead.
        on_iteration: told each iteration's record and its best candidate (progress, logs).
        foresee: passed to every race (`run_race`): lets the evaluator batch runs ahead.

    Returns:
        The best configuration, the final elites and the log of every run.

    Raises:
        BudgetError: if B is below irace's minimum (stated in the message).
    """
    plan, num_iterations = _plan(space, settings, seed, num_instances, tasks)
    run = _Run(num_iterations, settings.max_experiments)
    stop = None
    while stop is None:
        stop = _iterate(plan, run, evaluate, foresee)
        if stop is None and on_iteration is not None:
            on_iteration(run.records[-1], run.elites[0])
    if not run.elites:
        raise formulas.BudgetError('no race could be run with this budget')
    return IteratedRaceResult(
        run.elites[0], run.elites, MappingProxyType(run.candidates), tuple(run.records),
        tuple(run.evaluations), settings.max_experiments - run.remaining, stop, plan.tasks)
