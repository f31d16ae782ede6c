"""The paper's test: "A is significantly better than B" is a Wilcoxon rank-sum test at 95 %.

The two-sided Wilcoxon rank-sum test (Mann-Whitney U, as R's `wilcox.test` the paper used:
exact p-values below 50 observations a side without ties, else the normal approximation with
tie and continuity correction). When p < 1 - confidence, A is better if its rank sum is above
what equal distributions give (U_A > n_A n_B / 2), worse if below; otherwise no difference.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import enum
import math

import numpy as np
from scipy import stats

CONFIDENCE = 0.95
EXACT_BELOW = 50
"""R's wilcox.test computes exact p-values when both samples are smaller than this (no ties)."""


@enum.unique
class Outcome(enum.Enum):
    """What a comparison of A with B concludes (higher scores are better)."""

    BETTER = 'better'
    WORSE = 'worse'
    NO_DIFFERENCE = 'no difference'


@dataclass(frozen=True)
class RankSumTest:
    """The result of comparing sample A with sample B.

    Attributes:
        outcome: A better than, worse than, or not different from B.
        p_value: the two-sided p-value (1.0 when a sample is empty).
        u_statistic: Mann-Whitney U of A (nan when a sample is empty).
        size_a: n_A.
        size_b: n_B.
        median_a: A's median (nan when empty).
        median_b: B's median (nan when empty).
    """

    outcome: Outcome
    p_value: float
    u_statistic: float
    size_a: int
    size_b: int
    median_a: float
    median_b: float


def _median(values: np.ndarray) -> float:
    return float(np.median(values)) if values.size else float('nan')


def _method_of(x: np.ndarray, y: np.ndarray) -> str:
    """R's choice: exact below 50 observations a side without ties, else the normal one."""
    ties = np.unique(np.concatenate([x, y])).size < x.size + y.size
    return 'exact' if x.size < EXACT_BELOW and y.size < EXACT_BELOW and not ties else \
        'asymptotic'


def rank_sum_test(a: Sequence[float], b: Sequence[float],
                  confidence: float = CONFIDENCE) -> RankSumTest:
    """Compare A with B by a two-sided Wilcoxon rank-sum test.

    Args:
        a: scores of A (any length; higher is better).
        b: scores of B.
        confidence: the test's confidence (0.95: significant when p < 0.05).

    Returns:
        The outcome, p-value and U statistic. Empty samples, or samples all equal to one
        value, give no difference with p = 1.

    Raises:
        ValueError: on a confidence outside (0, 1).
    """
    if not 0.0 < confidence < 1.0:
        raise ValueError(f'confidence must be in (0, 1), got {confidence}')
    x, y = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    medians = (_median(x), _median(y))
    if x.size == 0 or y.size == 0:
        return RankSumTest(Outcome.NO_DIFFERENCE, 1.0, float('nan'), x.size, y.size, *medians)
    if np.unique(np.concatenate([x, y])).size == 1:
        return RankSumTest(Outcome.NO_DIFFERENCE, 1.0, x.size * y.size / 2.0, x.size, y.size,
                           *medians)
    result = stats.mannwhitneyu(x, y, alternative='two-sided', method=_method_of(x, y))
    u, p = float(result.statistic), float(result.pvalue)
    outcome = Outcome.NO_DIFFERENCE
    if p < 1.0 - confidence:
        outcome = Outcome.BETTER if u > x.size * y.size / 2.0 else Outcome.WORSE
    return RankSumTest(outcome, p, u, x.size, y.size, *medians)


def smallest_p_value(size_a: int, size_b: int) -> float:
    """Return the smallest two-sided p a rank-sum test of samples of these sizes can give.

    It is 2 / C(n_A + n_B, n_A), the exact test's p when the samples do not overlap at all;
    below 1 - CONFIDENCE the test can tell the samples apart, otherwise never (e.g. 1/3 for
    two designs against two, or for one against five).
    """
    if size_a == 0 or size_b == 0:
        return 1.0
    return min(1.0, 2 / math.comb(size_a + size_b, size_a))
