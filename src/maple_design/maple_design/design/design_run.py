"""One design run, end to end: the method's optimiser over journaled episodes, then the outputs.

Iterated F-race (Maple, its variants, Chocolate, the dummies) or EvoStick's evolution search
the method's space; every evaluation goes through the journal, so a run resumed from its folder
replays the journal and ends exactly as an uninterrupted one. The best control software is then
written in every format and assessed on fresh seeds, the first few recorded to MCAP.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from maple_controller.software import ControlSoftware
from maple_controller.software.automode_string import format_software
from maple_controller.software.neural_network import NeuralNetwork
from maple_controller.software.parameters import SoftwareError
from maple_controller.user_input import InputError, read_text_file
from maple_design.backends.backend import Backend
from maple_design.design.evaluation import EpisodeSetup, Evaluee, JournaledEvaluator
from maple_design.design.journal import Journal, JournalEntry
from maple_design.design.run_folder import RunConfig
from maple_design.episodes.missions import cached_mission
from maple_design.episodes.spec import EpisodeSpec
from maple_design.methods.evostick import EvolutionSettings, evolve
from maple_design.methods.methods import DesignMethod, method_by_name, MethodError, Optimiser
from maple_design.race.budget import BudgetError
from maple_design.race.candidates import Candidate, Task
from maple_design.race.iterated_race import check_race_budget, iterated_race, IterationRecord
from maple_design.race.parameter_file import parse_parameters
from maple_design.race.parameter_space import ConfigurationError
from maple_design.race.sampling import MAX_TRIES, sample_uniform, SamplingError
from maple_design.race.settings import Settings
from maple_design.recording.episode_recording import recording_name

POST_EVALUATION_FIRST_SEED = 2**31
"""Post-evaluation seeds are 2**31, 2**31 + 1, ...: outside irace's task seeds (1..2**31 - 1),
and the same for every design, so designs are compared on common random numbers."""
TRAINING_INSTANCES = 1
"""One mission file is one instance, as in AutoMoDe's irace scenarios: the task seed draws the
initial placement and every noise of an episode."""
POST_EVALUATION_CANDIDATE = -1
"""The journal's candidate id of the best's post-evaluation episodes."""

Progress = Callable[[int, str], None]
"""Told how many evaluations were answered, and a one-line status."""


@dataclass(frozen=True)
class DesignOutcome:
    """What a design run produced.

    Attributes:
        method: the method, resolved for the mission.
        best: the best control software.
        training_score: the best's mean score over its training evaluations.
        used: simulation runs used by the design.
        log: one line per iteration or generation.
        curve: (runs used, best's mean training score) after each iteration or generation.
    """

    method: DesignMethod
    best: ControlSoftware
    training_score: float
    used: int
    log: tuple[str, ...]
    curve: tuple[tuple[int, float], ...]


def _mean_training_score(entries: Sequence[JournalEntry], candidate: int) -> float:
    scores = [e.score for e in entries if e.candidate == candidate]
    return float(np.mean(scores)) if scores else float('nan')


def method_for_run(config: RunConfig) -> DesignMethod:
    """Return the run's method, resolved for its mission, with the run's own parameter file.

    Raises:
        MethodError: on an unknown method, or a parameter file given to EvoStick.
        ParameterFileError: naming the file, line and column of a malformed parameter file.
    """
    method = method_by_name(config.method, cached_mission(config.mission).objective.name)
    if config.parameters is None:
        if method.optimiser is not Optimiser.ITERATED_RACE or config.digits == method.digits:
            return method
        return dataclasses.replace(method, digits=config.digits)
    if method.optimiser is not Optimiser.ITERATED_RACE:
        raise MethodError(f'{config.method} has no parameter space: --parameters does not apply')
    text = read_text_file(config.parameters)
    parse_parameters(text, config.parameters, config.digits)  # its errors name the file
    return dataclasses.replace(method, grammar=text, digits=config.digits)


PROBED_CONFIGURATIONS = 32
"""Configurations of a user's parameter file turned into software before a run starts."""


def check_user_space(method: DesignMethod, source: str) -> None:
    """Raise unless a user's parameter file leaves something to design that the method can run.

    Checked before a run folder is made: a space whose parameters are all fixed, whose
    `[forbidden]` rules forbid everything sampled, or whose sampled configurations are no
    software of the method's kind would otherwise fail at the first evaluation.

    Raises:
        InputError: naming `source` and what is wrong.
    """
    space = method.space
    if space is None or space.num_variables == 0:
        raise InputError(source, 'every parameter is fixed (one value each): nothing to design')
    try:
        candidates = sample_uniform(space, PROBED_CONFIGURATIONS, 1, 0)
    except SamplingError:
        raise InputError(source, f'the [forbidden] rules forbid every one of {MAX_TRIES} '
                         'sampled configurations') from None
    try:
        for candidate in candidates:
            method.software_from_configuration(candidate.configuration)
    except (SoftwareError, MethodError, ConfigurationError) as error:
        raise InputError(source, f'a sampled configuration is no {method.kind.value.__name__} '
                         f'software of {method.name}: {error}') from None


def race_settings(config: RunConfig) -> Settings:
    """The scenario options of the run's race: its budget and iterations, irace's defaults."""
    return Settings(max_experiments=config.budget, num_iterations=config.iterations)


LOOKAHEAD_PER_WORKER = 32
"""Episodes per worker a small race step is topped up to by default. More foreseen runs make a
step dearer and are used less often, fewer leave batches unfilled; this is the balance
`bench/bench_race_overhead.py` found (docs/benchmarks.md, docs/commands.md)."""


def default_lookahead(jobs: int) -> int:
    """The episodes a small race step is topped up to by default: 32 per worker."""
    return jobs * LOOKAHEAD_PER_WORKER


class DesignRun:
    """Runs the design of `config` with its journal; see the module docstring."""

    def __init__(self, config: RunConfig, journal: Journal, pool: Backend, batch_size: int,
                 progress: Progress, lookahead: int = 0) -> None:
        """Prepare the method and the journaled evaluation of episodes.

        `lookahead`: a race's call that simulates fewer episodes is topped up to this many
        with the runs the race foresees (`EpisodeSetup.lookahead`); the results are the same.
        """
        self.config, self.journal, self.progress = config, journal, progress
        self.method = method_for_run(config)
        self.status = 'starting'
        self.evaluator = JournaledEvaluator(
            journal, EpisodeSetup(config.mission, config.profile, batch_size, config.substeps,
                                  lookahead),
            pool, on_evaluated=self._on_evaluated)
        self.assessor = JournaledEvaluator(
            journal, EpisodeSetup(config.mission, config.profile, batch_size), pool,
            on_evaluated=self._on_evaluated)
        """Scores the best on fresh seeds at the reference's sub-steps."""
        self._answered = 0
        self._software: dict[int, str] = {}
        self._calls = 0
        self.log: list[str] = []
        self.curve: list[tuple[int, float]] = []

    def run(self) -> DesignOutcome:
        """Design, and return the best software and the run's log."""
        if self.method.optimiser is Optimiser.EVOLUTION:
            best, used = self._evolve()
        else:
            best, used = self._race()
        return DesignOutcome(self.method, best, self.curve[-1][1] if self.curve else float('nan'),
                             used, tuple(self.log), tuple(self.curve))

    def _race(self) -> tuple[ControlSoftware, int]:
        foresee = self._foresee if self.evaluator.setup.lookahead else None
        result = iterated_race(self.method.space, race_settings(self.config),
                               self._evaluate_candidates, self.config.seed,
                               num_instances=TRAINING_INSTANCES, on_iteration=self._on_iteration,
                               foresee=foresee)
        return self.method.software_from_configuration(result.best.configuration), result.used

    def _software_of(self, candidate: Candidate) -> str:
        if candidate.id not in self._software:
            software = self.method.software_from_configuration(candidate.configuration)
            self._software[candidate.id] = format_software(software)
        return self._software[candidate.id]

    def _evaluee(self, candidate: Candidate) -> Evaluee:
        return Evaluee(candidate.id, candidate.iteration, self._software_of(candidate))

    def _evaluate_candidates(self, candidates: Sequence[Candidate],
                             tasks: Sequence[Task]) -> np.ndarray:
        return -self.evaluator.scores([self._evaluee(c) for c in candidates], tasks)

    def _foresee(self, runs: Iterator[tuple[Candidate, Task]]) -> None:
        self.evaluator.expect((self._evaluee(candidate), task) for candidate, task in runs)

    def _on_evaluated(self, count: int) -> None:
        self._answered += count
        self.progress(count, self.status)

    def _on_iteration(self, record: IterationRecord, best: Candidate) -> None:
        # Only the evaluations answered so far: a resumed run's journal already holds later ones.
        answered = self.journal.entries()[:self._answered]
        score = _mean_training_score(answered, best.id)
        self.curve.append((self._answered, score))
        self.status = (f'iteration {record.iteration}: {record.num_candidates} candidates, '
                       f'{len(record.elites)} survivors, best #{best.id} {score:.4g}')
        self.log.append(f'{self.status}; race used {record.used} runs ({record.race_stop.value})')

    def _evolve(self) -> tuple[ControlSoftware, int]:
        result = evolve(self.config.budget, self._evaluate_networks, self.config.seed,
                        num_instances=TRAINING_INSTANCES,
                        on_generation=self._on_generation)
        return result.best, result.used

    def _evaluate_networks(self, networks: Sequence[NeuralNetwork],
                           tasks: Sequence[Task]) -> np.ndarray:
        first = self._calls * len(networks)
        evaluees = [Evaluee(first + i, self._calls, format_software(network))
                    for i, network in enumerate(networks)]
        self._calls += 1
        return -self.evaluator.scores(evaluees, tasks)

    def _on_generation(self, record: object) -> None:
        score = -record.best_mean_cost
        self.curve.append((record.used, score))
        self.status = f'generation {record.generation}: best {score:.4g}'
        self.log.append(f'{self.status}; {record.used} runs used')


def check_design_budget(method: DesignMethod, budget: int, iterations: int | None = None) -> None:
    """Raise unless `budget` lets `method` run (irace's minimum, or one EvoStick generation).

    Args:
        method: the design method.
        budget: simulation runs.
        iterations: irace's nbIterations, or None for its default (the minimum depends on it).

    Raises:
        BudgetError: stating the minimum.
    """
    if method.optimiser is Optimiser.EVOLUTION:
        generation = EvolutionSettings().runs_per_generation
        if budget < generation:
            raise BudgetError(f'budget of {budget} runs is below the minimum of {generation} '
                              'runs (one EvoStick generation)')
        return
    check_race_budget(method.space, Settings(max_experiments=budget, num_iterations=iterations))


def post_evaluation_tasks(count: int) -> list[Task]:
    """Return the fresh assessment tasks: seeds 2**31, 2**31 + 1, ... (common to all designs)."""
    return [Task(k, 0, POST_EVALUATION_FIRST_SEED + k) for k in range(count)]


def post_evaluate(run: DesignRun, software: ControlSoftware, count: int) -> list[float]:
    """Score `software` on the post-evaluation tasks (journaled as candidate -1).

    They play the reference's physics sub-steps, whatever the design's training episodes play.
    """
    if count == 0:
        return []
    evaluee = Evaluee(POST_EVALUATION_CANDIDATE, 0, format_software(software))
    run.status = 'post-evaluation'
    return run.assessor.scores([evaluee], post_evaluation_tasks(count))[0].tolist()


def recorded_post_evaluation(config: RunConfig, software: ControlSoftware, folder: Path,
                             pool: Backend) -> list[Path]:
    """Record the first `config.record_count` post-evaluation episodes to MCAP in `folder`."""
    specs = [EpisodeSpec(config.mission, task.seed, format_software(software), config.profile)
             for task in post_evaluation_tasks(min(config.record_count, config.post_eval))]
    if not specs:
        return []
    pool.run(specs, record_dir=folder)
    return [folder / recording_name(spec) for spec in specs]
