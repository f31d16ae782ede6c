"""The elimination test reproduces irace 3.5's golden vectors and hand-made cases."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from maple_design.race.statistics import (
    critical_difference,
    elimination_test,
    friedman_test,
    pair_test,
    signed_rank_distribution,
    wilcoxon_signed_rank,
)

GOLDEN = Path(__file__).resolve().parents[1] / 'data' / 'irace-golden' / 'friedman.json'


def golden_entries():
    # Missing golden data must fail the suite, never skip it.
    assert GOLDEN.is_file(), f'golden vectors missing: {GOLDEN}'
    entries = json.loads(GOLDEN.read_text())
    assert len(entries) == 5
    return entries


def test_the_golden_file_is_present_and_complete():
    entries = golden_entries()
    assert sum(bool(e.get('wilcoxon')) for e in entries) == 1


@pytest.mark.parametrize('index', range(5))
def test_every_field_of_the_irace_golden_vectors_is_reproduced(index):
    entry = golden_entries()[index]
    outcome = elimination_test(np.array(entry['y'], dtype=np.float64), alpha=0.05)
    assert outcome.p_value == pytest.approx(entry['p_value'], abs=1e-12, rel=0)
    assert outcome.alive.tolist() == entry['alive_after']
    assert outcome.dropped_any == entry['dropped_any']
    if entry.get('wilcoxon'):
        assert outcome.ranks_sum is None
    else:
        assert outcome.ranks_sum.tolist() == entry['ranks_sum']  # exactly
        assert outcome.p_value == pytest.approx(entry['r_friedman_p'], abs=1e-12, rel=0)


def test_the_friedman_p_value_equals_scipy_friedman_without_ties():
    rng = np.random.default_rng(4)
    costs = rng.normal(size=(9, 5)) + np.arange(5) * 0.3
    expected = stats.friedmanchisquare(*costs.T).pvalue
    assert friedman_test(costs).p_value == pytest.approx(expected, abs=1e-12)


def test_survivors_are_those_within_the_critical_difference_of_the_best():
    # 6 tasks, 4 configurations with the same order everywhere: ranks 1, 2, 3, 4 on each task.
    costs = np.tile([1.0, 2.0, 3.0, 4.0], (6, 1))
    outcome = friedman_test(costs)
    assert outcome.ranks_sum.tolist() == [6, 12, 18, 24]
    # n A - sum R^2 = 6 * 180 - 1080 = 0, so CD = 0: only the best survives
    assert critical_difference(np.tile([1.0, 2.0, 3.0, 4.0], (6, 1)), 0.05) == 0.0
    assert outcome.alive.tolist() == [True, False, False, False]
    assert outcome.dropped_any


def test_the_critical_difference_is_conovers_formula():
    ranks = np.array([[1, 2, 3], [2, 1, 3], [1, 3, 2], [1, 2, 3]], dtype=float)
    n, k = ranks.shape
    a, r = (ranks ** 2).sum(), ranks.sum(axis=0)
    expected = stats.t.ppf(0.975, (n - 1) * (k - 1)) * math.sqrt(
        2 * (n * a - (r ** 2).sum()) / ((n - 1) * (k - 1)))
    assert critical_difference(ranks, 0.05) == pytest.approx(expected)


def test_nothing_is_eliminated_when_the_friedman_test_is_not_significant():
    costs = np.array([[1, 2, 3], [3, 2, 1], [2, 3, 1], [1, 3, 2], [3, 1, 2]], dtype=float)
    outcome = friedman_test(costs)
    assert outcome.p_value > 0.05 and outcome.alive.all() and not outcome.dropped_any


def test_complete_ties_on_every_task_give_no_test():
    outcome = friedman_test(np.ones((5, 3)))
    assert math.isnan(outcome.p_value) and outcome.alive.all() and not outcome.dropped_any


def test_with_two_alive_a_dominated_one_is_dropped_without_a_test():
    costs = np.array([[1.0, 2.0], [1.0, 1.0], [0.5, 3.0]])
    outcome = pair_test(costs)
    assert outcome.alive.tolist() == [True, False] and math.isnan(outcome.p_value)
    assert pair_test(costs[:, ::-1]).alive.tolist() == [False, True]


def test_with_two_alive_a_significant_wilcoxon_drops_the_worse_one():
    # 10 tasks, the second is worse on 9: exact two-sided p = 2 * 2 / 1024 < 0.05
    first = np.arange(10, dtype=float)
    second = first + np.linspace(1, 2, 10)
    second[0] = first[0] - 0.5
    outcome = elimination_test(np.column_stack([first, second]))
    assert outcome.alive.tolist() == [True, False]
    expected = stats.wilcoxon(first, second, method='exact').pvalue
    assert outcome.p_value == pytest.approx(expected, abs=1e-12)


def test_the_exact_signed_rank_distribution_sums_to_one_and_is_symmetric():
    probabilities = signed_rank_distribution(7)
    assert probabilities.sum() == pytest.approx(1.0)
    assert np.allclose(probabilities, probabilities[::-1])
    assert probabilities[0] == 2.0 ** -7


def test_with_ties_the_normal_approximation_matches_r():
    # Ties in |d| force R's normal approximation with continuity and tie corrections.
    d = np.array([1.0, -1.0, 2.0, 2.0, 3.0, 3.0, 3.0, 4.0, 5.0, -0.5])
    p_value, sign = wilcoxon_signed_rank(d)
    ranks = stats.rankdata(np.abs(d))
    v = ranks[d > 0].sum()
    n = d.size
    _, t = np.unique(ranks, return_counts=True)
    sigma = math.sqrt(n * (n + 1) * (2 * n + 1) / 24 - ((t ** 3 - t).sum()) / 48)
    z = (v - n * (n + 1) / 4 - 0.5) / sigma
    assert p_value == pytest.approx(2 * stats.norm.sf(z), abs=1e-12)
    assert sign == 1


def test_one_alive_is_not_tested():
    outcome = elimination_test(np.ones((5, 1)))
    assert outcome.alive.tolist() == [True] and not outcome.dropped_any
