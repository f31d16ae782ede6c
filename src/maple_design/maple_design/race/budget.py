"""The named one-line budget formulas of irace 3.5 (docs/reference-model.md, "The race").

Notation: d = number of non-fixed parameters, B = maxExperiments, j = iteration
(from 1), N_iter = planned iterations, N_min = minimum survivors, mu, T_each = eachTest,
T_new = elitistNewInstances. All quantities are counts of target runs (experiments).
"""

from __future__ import annotations

import math

MAX_CONFIGURATIONS = 1024


class BudgetError(ValueError):
    """A budget that irace would refuse; the message states the minimum."""


def _floor_log2(count: int) -> int:
    if count < 1:
        raise ValueError(f'the number of parameters d must be >= 1, got {count}')
    return count.bit_length() - 1  # exact floor(log2 d), no floating point


def iteration_count(num_variables: int) -> int:
    """Planned number of iterations, `N_iter = floor(2 + log2 d)` (computeNbIterations)."""
    return 2 + _floor_log2(num_variables)


def survivor_threshold(num_variables: int) -> int:
    """Minimum survivors of a race, `N_min = floor(2 + log2 d)` (computeTerminationOfRace)."""
    return 2 + _floor_log2(num_variables)


def effective_mu(mu: int, first_test: int) -> int:
    """The mu irace 3.5 uses: `max(mu, firstTest)`."""
    return max(mu, first_test)


def iteration_budget(remaining: int, num_iterations: int, iteration: int) -> int:
    """Budget of iteration j from what is left, `B_j = floor(B_remaining / (N_iter - j + 1))`."""
    if iteration > num_iterations:
        raise ValueError(f'iteration {iteration} beyond N_iter = {num_iterations}; extend first')
    return remaining // (num_iterations - iteration + 1)


def extended_iteration_count(num_iterations: int, iteration: int) -> int:
    """N_iter after irace's extension: `N_iter := j` when `j > N_iter` (R/irace.R:916).

    Only when the user did not fix nbIterations; the iteration then gets all that is left.
    """
    return max(num_iterations, iteration)


def round_up_to_multiple(value: int, multiple: int) -> int:
    """Smallest multiple of `multiple` that is >= value."""
    return -(-value // multiple) * multiple


def candidate_count(iteration_budget: int, iteration: int, mu: int, each_test: int,
                    num_elites: int = 0, num_old_tasks: int = 0, new_tasks: int = 1,
                    elitist: bool = True, cap: int = MAX_CONFIGURATIONS) -> int:
    """Configurations raced in iteration j, N_j (computeNbConfigurations).

    Iteration 1 or non-elitist: `min(cap, floor(B_j / (mu + T_each min(5, j))))`. Elitist j >= 2:
    `min(cap, floor((B_j + n_elites n_old) / max(mu + T_each min(5, j),
    roundUpToMultiple(n_old + T_new, T_each))))`, crediting the reused elite results.

    Args:
        iteration_budget: B_j, runs.
        iteration: j.
        mu: the effective mu.
        each_test: T_each.
        num_elites: elites entering the race.
        num_old_tasks: n_old, tasks already used in the run.
        new_tasks: T_new.
        elitist: elitist racing.
        cap: irace's maxConfigurations (1024).

    Returns:
        N_j, including the elites.
    """
    per_candidate = mu + each_test * min(5, iteration)
    if iteration == 1 or not elitist:
        return min(cap, iteration_budget // per_candidate)
    per_candidate = max(per_candidate,
                        round_up_to_multiple(num_old_tasks + new_tasks, each_test))
    return min(cap, (iteration_budget + num_elites * num_old_tasks) // per_candidate)


def first_test_affordable(num_candidates: int, num_elites: int, mu: int, new_tasks: int,
                          iteration_budget: int, elitist: bool = True) -> bool:
    """Stop rule 6 negated: all configurations can reach the first test.

    Elitist: `(N_j - n_elites) mu + n_elites min(T_new, mu) <= B_j`; otherwise `N_j mu <= B_j`.
    """
    if not elitist:
        return num_candidates * mu <= iteration_budget
    cost = (num_candidates - num_elites) * mu + num_elites * min(new_tasks, mu)
    return cost <= iteration_budget


def minimum_budget(num_variables: int, mu: int, each_test: int, new_tasks: int = 1,
                   elitist: bool = True, num_iterations: int | None = None,
                   min_survivors: int | None = None) -> int:
    """The smallest maxExperiments irace accepts (computeMinimumBudget).

    Elitist: `(N_min+1) N_iter (mu + T_each + (N_iter-1) max(T_each, T_new))` for N_iter <= 5,
    else `(N_min+1) N_iter (mu + T_each + (N_iter-5) T_new + 5 max(T_each, T_new))`;
    non-elitist `(N_min+1) N_iter (mu + 5 T_each)`. d=5 gives 180, d=50 gives 728.
    """
    iterations = num_iterations or iteration_count(num_variables)
    survivors = min_survivors or survivor_threshold(num_variables)
    factor = (survivors + 1) * iterations
    if not elitist:
        return factor * (mu + 5 * each_test)
    widest = max(each_test, new_tasks)
    if iterations <= 5:
        return factor * (mu + each_test + (iterations - 1) * widest)
    return factor * (mu + each_test + (iterations - 5) * new_tasks + 5 * widest)


def check_budget(max_experiments: int, minimum: int) -> None:
    """Raise if the budget is below irace's minimum.

    Raises:
        BudgetError: stating the minimum.
    """
    if max_experiments < minimum:
        raise BudgetError(f'budget of {max_experiments} runs is below the minimum of {minimum} '
                          'runs that irace requires for this parameter space')


def task_count(max_experiments: int, min_survivors: int) -> int:
    """Tasks generated up front in irace 3.5, `ceil(B / N_min)`."""
    return math.ceil(max_experiments / min_survivors)


def sd_shrink_factor(num_new: int, num_variables: int) -> float:
    """Per-iteration factor of the sampling sd, `(1 / N_new)^(1 / d)`."""
    return (1.0 / num_new) ** (1.0 / num_variables)


def probability_cap(num_variables: int) -> float:
    """Cap on a categorical probability in elitist mode, `0.2^(1 / d)`."""
    return 0.2 ** (1.0 / num_variables)
