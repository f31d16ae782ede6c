"""irace 3.5's elimination test on a cost matrix: Friedman plus rank-sum critical difference.

As irace 3.5 tests (docs/reference-model.md, "The race"): with more than two alive
configurations, the Friedman test with tie correction and, if significant, Conover's critical
difference on rank sums against the best; with exactly two, the paired Wilcoxon signed-rank
test (exact unless there are zeros or ties, as R's `wilcox.test`) after a dominance shortcut.
Costs are minimised.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np
from numpy.typing import NDArray
from scipy import special, stats

EXACT_WILCOXON_LIMIT = 50  # R's wilcox.test is exact below 50 non-zero differences


@dataclass(frozen=True)
class TestOutcome:
    """The result of one elimination test.

    Attributes:
        alive: (k,) bool, which of the tested configurations survive.
        p_value: of the test run; NaN when no test was needed (one configuration, or the
            two-configuration dominance shortcut).
        ranks_sum: (k,) float64 Friedman rank sums, or None for the two-configuration case.
        dropped_any: whether any configuration was eliminated.
    """

    alive: NDArray[np.bool_]
    p_value: float
    ranks_sum: NDArray[np.float64] | None
    dropped_any: bool


def friedman_ranks(costs: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rank of each configuration on each task, ties averaged, 1 = lowest cost.

    Args:
        costs: (n, k) float64, n tasks by k configurations.

    Returns:
        (n, k) float64 ranks.
    """
    return stats.rankdata(costs, axis=1, method='average')


def _tie_term(ranks: NDArray[np.float64]) -> float:
    """Sum over tasks and tie groups of t^3 - t."""
    total = 0.0
    for row in ranks:
        _, counts = np.unique(row, return_counts=True)
        total += float(np.sum(counts.astype(np.float64) ** 3 - counts))
    return total


def friedman_statistic(ranks: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
    """Tie-corrected Friedman statistic T and the rank sums R (equal to R's friedman.test).

    `T = 12 sum_j (R_j - n(k+1)/2)^2 / (n k (k+1) - sum (t^3 - t) / (k - 1))`.

    Args:
        ranks: (n, k) float64 from `friedman_ranks`.

    Returns:
        (T, (k,) rank sums); T is NaN when every task is a complete tie.
    """
    n, k = ranks.shape
    sums = ranks.sum(axis=0)
    numerator = 12.0 * float(np.sum((sums - n * (k + 1) / 2.0) ** 2))
    denominator = n * k * (k + 1) - _tie_term(ranks) / (k - 1)
    statistic = numerator / denominator if denominator != 0 else math.nan
    return statistic, sums


def critical_difference(ranks: NDArray[np.float64], alpha: float) -> float:
    """Conover's critical difference on rank sums (Conover 1999, pp. 369-371).

    `CD = t_{1-alpha/2, (n-1)(k-1)} sqrt(2 (n A - sum_j R_j^2) / ((n-1)(k-1)))`, A = sum r_ij^2.
    """
    n, k = ranks.shape
    dof = (n - 1) * (k - 1)
    sums = ranks.sum(axis=0)
    spread = n * float(np.sum(ranks ** 2)) - float(np.sum(sums ** 2))
    return float(stats.t.ppf(1.0 - alpha / 2.0, dof)) * math.sqrt(2.0 * spread / dof)


def friedman_test(costs: NDArray[np.float64], alpha: float = 0.05) -> TestOutcome:
    """The `aux2.friedman` of irace: Friedman test, then keep those within CD of the best.

    Args:
        costs: (n, k) float64, n >= 2 tasks by k >= 2 configurations, minimised.
        alpha: significance level.

    Returns:
        The outcome; nothing is eliminated unless p < alpha.
    """
    ranks = friedman_ranks(np.asarray(costs, dtype=np.float64))
    statistic, sums = friedman_statistic(ranks)
    k = ranks.shape[1]
    p_value = float(special.chdtrc(k - 1, statistic)) if not math.isnan(statistic) else math.nan
    alive = np.ones(k, dtype=bool)
    if not math.isnan(p_value) and p_value < alpha:
        cd = critical_difference(ranks, alpha)
        order = np.argsort(sums, kind='stable')
        best = sums[order[0]]
        for position, j in enumerate(order[1:], start=1):
            if abs(sums[j] - best) > cd:
                alive[order[position:]] = False
                break
    return TestOutcome(alive, p_value, sums, bool(not alive.all()))


def signed_rank_distribution(n: int) -> NDArray[np.float64]:
    """P(V = v) for v = 0..n(n+1)/2, the exact null distribution of the signed-rank sum."""
    counts = np.zeros(n * (n + 1) // 2 + 1, dtype=np.float64)
    counts[0] = 1.0
    for rank in range(1, n + 1):
        counts[rank:] = counts[rank:] + counts[:-rank].copy()
    return counts / 2.0 ** n


def wilcoxon_signed_rank(differences: NDArray[np.float64]) -> tuple[float, float]:
    """Two-sided paired Wilcoxon test and location sign as R's `wilcox.test(conf.int=TRUE)`.

    Exact (with the Hodges-Lehmann estimate, the median of the Walsh averages) when there are
    fewer than 50 non-zero differences and no zeros or ties; otherwise the normal approximation
    with continuity and tie corrections, whose estimate (a root of the standardised statistic
    in the shift) has the sign of the statistic at zero shift.

    Args:
        differences: (n,) float64 paired differences x - y.

    Returns:
        (p value, estimate sign in {-1, 0, 1}).
    """
    d = np.asarray(differences, dtype=np.float64)
    zeros = bool(np.any(d == 0))
    d = d[d != 0]
    n = d.size
    ranks = stats.rankdata(np.abs(d))
    ties = np.unique(ranks).size != n
    statistic = float(ranks[d > 0].sum())
    if n < EXACT_WILCOXON_LIMIT and not zeros and not ties:
        return _exact_wilcoxon(d, statistic), _walsh_median_sign(d)
    return _approximate_wilcoxon(ranks, statistic)


def _exact_wilcoxon(d: NDArray[np.float64], statistic: float) -> float:
    n = d.size
    probabilities = signed_rank_distribution(n)
    v = int(round(statistic))
    if statistic > n * (n + 1) / 4.0:
        tail = float(probabilities[v:].sum())
    else:
        tail = float(probabilities[:v + 1].sum())
    return min(1.0, 2.0 * tail)


def _walsh_median_sign(d: NDArray[np.float64]) -> int:
    pairs = np.add.outer(d, d)[np.triu_indices(d.size)] / 2.0
    return int(np.sign(np.median(pairs)))


def _approximate_wilcoxon(ranks: NDArray[np.float64], statistic: float) -> tuple[float, int]:
    n = ranks.size
    if n == 0:
        return math.nan, 0
    z = statistic - n * (n + 1) / 4.0
    _, counts = np.unique(ranks, return_counts=True)
    variance = n * (n + 1) * (2 * n + 1) / 24.0 - float(np.sum(counts ** 3 - counts)) / 48.0
    if variance <= 0:
        return math.nan, 0
    z = (z - math.copysign(0.5, z) * (z != 0)) / math.sqrt(variance)
    p_value = 2.0 * min(float(special.ndtr(z)), float(special.ndtr(-z)))
    return min(1.0, p_value), int(np.sign(z))


def pair_test(costs: NDArray[np.float64], alpha: float = 0.05) -> TestOutcome:
    """The two-survivor case of irace: dominance shortcut, else the paired Wilcoxon test.

    Args:
        costs: (n, 2) float64, minimised.
        alpha: significance level.

    Returns:
        The outcome; `ranks_sum` is None.
    """
    first, second = np.asarray(costs, dtype=np.float64).T
    alive = np.ones(2, dtype=bool)
    if np.all(first <= second):
        alive[1] = False
        return TestOutcome(alive, math.nan, None, True)
    if np.all(second <= first):
        alive[0] = False
        return TestOutcome(alive, math.nan, None, True)
    p_value, sign = wilcoxon_signed_rank(first - second)
    if not math.isnan(p_value) and p_value < alpha and sign != 0:
        alive[0 if sign > 0 else 1] = False
    return TestOutcome(alive, p_value, None, bool(not alive.all()))


def elimination_test(costs: NDArray[np.float64], alpha: float = 0.05) -> TestOutcome:
    """The `aux_friedman` of irace: the test for the alive configurations' columns.

    Args:
        costs: (n, k) float64, all tasks so far by the alive configurations, minimised.
        alpha: significance level (1 - confidence).

    Returns:
        The outcome (k = 1: nothing to test, all alive).
    """
    costs = np.asarray(costs, dtype=np.float64)
    k = costs.shape[1]
    if k == 1:
        return TestOutcome(np.ones(1, dtype=bool), math.nan, np.full(1, float(len(costs))), False)
    if k == 2:
        return pair_test(costs, alpha)
    return friedman_test(costs, alpha)
