"""EvoStick's evolutionary algorithm (Francesca et al. 2014), pure given evaluate.

Generation g: every individual of the population (100) runs on the same `evaluations` (10)
tasks, drawn fresh for the generation (common random numbers: differences between individuals
are not differences of luck in placements or seeds). Individuals are ranked by their mean cost
on those tasks (cost = -score, minimised; ties keep population order). The `elites` (20) best
are kept unchanged, elites included in the next generation's evaluations; the other 80 are
children: child c copies elite c mod 20 (each elite has exactly four children, so no elite is
lost to an unlucky draw) and adds N(0, sd^2) to each of the 50 weights, clipped to [-5, 5].
The first population is uniform in [-5, 5). There is no crossover.

Mutation sd: 1.0 by default. Francesca et al. (2014) say "Gaussian mutation" without a value in
the material we have; 1.0 is a tenth of the weight range [-5, 5], large enough to move a
network across the sigmoid's plateaus in a few generations and small enough that a child
stays near its parent (a weight change of 1 on one input of an e-puck network is a visible
but not total change of the wheel command). It is a setting, recorded with every run.

Budget in simulation runs, as for the other methods: a generation costs population x
evaluations runs (1000); generations run while the next one fits, so the runs used are
floor(budget / 1000) x 1000, never more than the budget.

The answer is the best elite of the last generation by its mean cost over every evaluation
it ever had (an elite that survived several generations was evaluated 10 times in each, so
this mean is the best estimate of its true cost and less flattered by one lucky generation);
ties go to the better-ranked elite in the last generation.

Keyed randomness, `Stream.EVOLUTION`, seed = the run seed:
    robot 0, step 0, draw 50 k + w: uniform of weight w of first-generation individual k;
    robot 1, step g, draw 2 t / 2 t + 1: instance / seed of task t of generation g;
    robot 2, step g, draw 50 c + w: standard normal (`randomness.standard_normal`) of
        weight w of child c bred from generation g's elites.
So every draw is fixed by (seed, generation, position), whatever `evaluate` does.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from maple_controller.randomness import check_seed, integers, standard_normal, Stream, uniform
from maple_controller.software.neural_network import NeuralNetwork, NUM_WEIGHTS, WEIGHT_BOUND
from maple_design.race.candidates import Task
from maple_design.race.instances import MAX_TASK_SEED

Evaluate = Callable[[Sequence[NeuralNetwork], Sequence[Task]], ArrayLike]
"""(networks, tasks) -> (len(networks), len(tasks)) float costs (-score), no NaN."""
_ROBOT_INITIAL, _ROBOT_TASKS, _ROBOT_MUTATION = 0, 1, 2


class EvolutionError(ValueError):
    """Bad settings, budget, seed or instance count, or costs of the wrong shape."""


@dataclass(frozen=True)
class EvolutionSettings:
    """EvoStick's algorithm settings (defaults: docs/reference-model.md, "Architectures").

    Attributes:
        population: individuals per generation.
        evaluations: runs of each individual per generation (on the same tasks).
        elites: best individuals kept unchanged.
        mutation_sd: standard deviation of the Gaussian added to each weight of a child.

    Raises:
        EvolutionError: naming the setting at fault.
    """

    population: int = 100
    evaluations: int = 10
    elites: int = 20
    mutation_sd: float = 1.0

    def __post_init__(self) -> None:
        """Check the settings."""
        for name in ('population', 'evaluations', 'elites'):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise EvolutionError(f'{name} must be an integer >= 1, got {value!r}')
        if self.elites >= self.population:
            raise EvolutionError(f'elites ({self.elites}) must be below population '
                                 f'({self.population})')
        sd = self.mutation_sd
        if isinstance(sd, bool) or not isinstance(sd, (int, float)) or not (
                math.isfinite(sd) and sd > 0):
            raise EvolutionError(f'mutation_sd must be a finite real > 0, got {sd!r}')

    @property
    def runs_per_generation(self) -> int:
        """Simulation runs one generation costs: population x evaluations."""
        return self.population * self.evaluations


@dataclass(frozen=True)
class EvolutionEvaluation:
    """One simulation run: an individual on a task.

    Attributes:
        generation: g, from 0. individual: the individual's id (first generation 0..99,
            children numbered on from there). task: the run's instance and seed. cost: -score.
    """

    generation: int
    individual: int
    task: Task
    cost: float


@dataclass(frozen=True)
class GenerationRecord:
    """One generation, for the log and a progress display.

    Attributes:
        generation: g. used: runs used so far, this generation included.
        best_mean_cost: the best individual's mean cost on this generation's tasks.
        elites: ids of the elites, best first.
    """

    generation: int
    used: int
    best_mean_cost: float
    elites: tuple[int, ...]


@dataclass(frozen=True)
class EvolutionResult:
    """What `evolve` returns.

    Attributes:
        best: the designed network. best_id: its individual id.
        best_mean_cost: its mean cost over all its evaluations; best_evaluations: how many.
        used: simulation runs used (a multiple of runs_per_generation, at most the budget).
        generations: one record per generation. evaluations: every run, in order.
    """

    best: NeuralNetwork
    best_id: int
    best_mean_cost: float
    best_evaluations: int
    used: int
    generations: tuple[GenerationRecord, ...]
    evaluations: tuple[EvolutionEvaluation, ...]


def initial_weights(seed: int, population: int) -> NDArray[np.float64]:
    """(population, 50) float64 weights uniform in [-5, 5) (robot 0 of the key layout)."""
    draws = uniform(seed, Stream.EVOLUTION, _ROBOT_INITIAL, 0, np.arange(population * NUM_WEIGHTS))
    return (draws.reshape(population, NUM_WEIGHTS) * 2.0 - 1.0) * WEIGHT_BOUND


def generation_tasks(seed: int, generation: int, count: int,
                     num_instances: int) -> tuple[Task, ...]:
    """The `count` tasks of a generation: instance uniform in 0..num_instances-1, seed 1..2^31-1.

    Task indices run on across generations (generation g has g*count .. g*count + count-1).
    """
    draws = np.arange(count)
    instances = integers(0, num_instances - 1, seed, Stream.EVOLUTION, _ROBOT_TASKS, generation,
                         2 * draws)
    seeds = integers(1, MAX_TASK_SEED, seed, Stream.EVOLUTION, _ROBOT_TASKS, generation,
                     2 * draws + 1)
    return tuple(Task(generation * count + t, int(instances[t]), int(seeds[t]))
                 for t in range(count))


def mutated_children(elite_weights: NDArray[np.float64], count: int, seed: int, generation: int,
                     sd: float) -> NDArray[np.float64]:
    """(count, 50) children: child c is elite c mod E plus N(0, sd^2) noise, clipped to [-5, 5].

    Args:
        elite_weights: (E, 50) float64, the elites best first.
        count: children wanted.
        seed: the run seed.
        generation: g, the generation whose elites breed.
        sd: mutation standard deviation.

    Returns:
        (count, 50) float64 weights in [-5, 5].
    """
    parents = elite_weights[np.arange(count) % len(elite_weights)]
    noise = standard_normal(seed, Stream.EVOLUTION, _ROBOT_MUTATION, generation,
                            np.arange(count * NUM_WEIGHTS)).reshape(count, NUM_WEIGHTS)
    return np.clip(parents + sd * noise, -WEIGHT_BOUND, WEIGHT_BOUND)


@dataclass
class _Run:
    """The evolution's working state, local to one `evolve` call."""

    ids: NDArray[np.int64]
    weights: NDArray[np.float64]
    next_id: int
    total: dict[int, float]
    count: dict[int, int]
    evaluations: list[EvolutionEvaluation]
    records: list[GenerationRecord]


def _costs(evaluate: Evaluate, networks: Sequence[NeuralNetwork],
           tasks: Sequence[Task]) -> NDArray[np.float64]:
    costs = np.asarray(evaluate(networks, tasks), dtype=np.float64)
    if costs.shape != (len(networks), len(tasks)) or np.isnan(costs).any():
        raise EvolutionError(f'evaluate returned costs of shape {costs.shape} (NaN: '
                             f'{bool(np.isnan(costs).any())}); expected '
                             f'({len(networks)}, {len(tasks)}), no NaN')
    return costs


def _generation(run: _Run, generation: int, evaluate: Evaluate, seed: int, num_instances: int,
                settings: EvolutionSettings) -> NDArray[np.int64]:
    """Evaluate the population on the generation's tasks; return the elites' positions."""
    tasks = generation_tasks(seed, generation, settings.evaluations, num_instances)
    networks = [NeuralNetwork(tuple(row)) for row in run.weights.tolist()]
    costs = _costs(evaluate, networks, tasks)
    for identity, row in zip(run.ids.tolist(), costs.tolist(), strict=True):
        run.total[identity] = run.total.get(identity, 0.0) + sum(row)
        run.count[identity] = run.count.get(identity, 0) + len(row)
        run.evaluations += [EvolutionEvaluation(generation, identity, task, cost)
                            for task, cost in zip(tasks, row, strict=True)]
    means = costs.mean(axis=1)
    elites = np.argsort(means, kind='stable')[:settings.elites]
    run.records.append(GenerationRecord(
        generation, (generation + 1) * settings.runs_per_generation, float(means[elites[0]]),
        tuple(int(i) for i in run.ids[elites])))
    return elites


def _breed(run: _Run, elites: NDArray[np.int64], generation: int, seed: int,
           settings: EvolutionSettings) -> None:
    count = settings.population - settings.elites
    children = mutated_children(run.weights[elites], count, seed, generation,
                                settings.mutation_sd)
    run.weights = np.vstack((run.weights[elites], children))
    run.ids = np.concatenate((run.ids[elites], np.arange(run.next_id, run.next_id + count)))
    run.next_id += count


def _check(budget: int, num_instances: int, settings: EvolutionSettings) -> int:
    """Return the number of generations the budget affords."""
    for name, value in (('budget', budget), ('num_instances', num_instances)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise EvolutionError(f'{name} must be an integer >= 1, got {value!r}')
    generations = budget // settings.runs_per_generation
    if generations < 1:
        raise EvolutionError(f'budget {budget} is below one generation '
                             f'({settings.runs_per_generation} runs)')
    return generations


def evolve(budget: int, evaluate: Evaluate, seed: int, num_instances: int,
           settings: EvolutionSettings | None = None,
           on_generation: Callable[[GenerationRecord], None] | None = None) -> EvolutionResult:
    """Design an EvoStick network (see the module docstring for the algorithm and its keys).

    Args:
        budget: simulation runs allowed (at least one generation's).
        evaluate: runs networks on tasks; returns (networks, tasks) costs, -score.
        seed: the run seed, an integer in [0, 2**64 - 1].
        num_instances: size of the training set of initial placements.
        settings: the algorithm's settings (default: the reference's).
        on_generation: called with each generation's record (a progress display).

    Returns:
        The best network, the runs used, and the log of every evaluation.

    Raises:
        EvolutionError: for a bad budget, instance count or settings, or costs of the wrong
            shape or with NaN.
        SeedError: for a bad seed.
    """
    settings = EvolutionSettings() if settings is None else settings
    seed = check_seed(seed)
    generations = _check(budget, num_instances, settings)
    run = _Run(np.arange(settings.population), initial_weights(seed, settings.population),
               settings.population, {}, {}, [], [])
    for generation in range(generations):
        elites = _generation(run, generation, evaluate, seed, num_instances, settings)
        if on_generation is not None:
            on_generation(run.records[-1])
        if generation + 1 < generations:
            _breed(run, elites, generation, seed, settings)
    return _result(run, elites, generations * settings.runs_per_generation)


def _result(run: _Run, elites: NDArray[np.int64], used: int) -> EvolutionResult:
    means = [run.total[int(run.ids[i])] / run.count[int(run.ids[i])] for i in elites]
    best = elites[int(np.argmin(means))]  # argmin keeps the first (better-ranked) of ties
    identity = int(run.ids[best])
    return EvolutionResult(
        NeuralNetwork(tuple(run.weights[best].tolist())), identity, min(means),
        run.count[identity], used, tuple(run.records), tuple(run.evaluations))
