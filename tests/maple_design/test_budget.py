"""The budget formulas, with numbers worked by hand from irace-facts section 1."""

from __future__ import annotations

import pytest

from maple_design.race import budget


@pytest.mark.parametrize('d, expected', [(1, 2), (2, 3), (3, 3), (4, 4), (5, 4), (7, 4), (8, 5),
                                         (10, 5), (20, 6), (30, 6), (50, 7), (100, 8),
                                         (133, 9)])
def test_iterations_and_survivors_are_floor_of_two_plus_log2_d(d, expected):
    # facts table: d = 5, 10, 20, 30, 50, 100 -> 4, 5, 6, 6, 7, 8
    assert budget.iteration_count(d) == expected
    assert budget.survivor_threshold(d) == expected


def test_d_must_be_positive():
    with pytest.raises(ValueError, match='d must be >= 1'):
        budget.iteration_count(0)


def test_the_iteration_budget_splits_what_is_left_over_the_remaining_iterations():
    assert budget.iteration_budget(500, 4, 1) == 125       # facts: d=5, B=500 -> B_1 = 125
    assert budget.iteration_budget(5000, 4, 1) == 1250
    assert budget.iteration_budget(380, 4, 2) == 126       # floor(380 / 3)
    assert budget.iteration_budget(77, 4, 4) == 77         # last planned iteration: all of it


def test_past_the_planned_iterations_n_iter_becomes_j_and_takes_everything():
    assert budget.extended_iteration_count(4, 5) == 5
    assert budget.extended_iteration_count(4, 3) == 4
    assert budget.iteration_budget(40, budget.extended_iteration_count(4, 5), 5) == 40
    with pytest.raises(ValueError, match='extend first'):
        budget.iteration_budget(40, 4, 5)


def test_mu_is_at_least_first_test():
    assert budget.effective_mu(5, 5) == 5
    assert budget.effective_mu(2, 5) == 5
    assert budget.effective_mu(8, 5) == 8


def test_first_iteration_candidates():
    # facts: d=5, B=500 -> N_1 = floor(125 / (5 + 1)) = 20; B=5000 -> floor(1250 / 6) = 208
    assert budget.candidate_count(125, 1, 5, 1) == 20
    assert budget.candidate_count(1250, 1, 5, 1) == 208


def test_the_1024_cap_binds_at_automode_budgets():
    # facts: d=50, B=200000: B_1 = floor(200000 / 7) = 28571, floor(28571 / 6) = 4761 -> 1024
    b1 = budget.iteration_budget(200000, budget.iteration_count(50), 1)
    assert b1 == 28571
    assert budget.candidate_count(b1, 1, 5, 1, cap=10**9) == 4761
    assert budget.candidate_count(b1, 1, 5, 1) == 1024


def test_elitist_iterations_credit_the_reused_elite_results():
    # j=3, B_3 = 200, 4 elites, 12 old tasks, T_new 1:
    # floor((200 + 4 * 12) / max(5 + 1 * 3, 12 + 1)) = floor(248 / 13) = 19
    assert budget.candidate_count(200, 3, 5, 1, num_elites=4, num_old_tasks=12) == 19
    # few old tasks: the denominator is mu + T_each min(5, j) = 5 + 5 at j = 7
    assert budget.candidate_count(200, 7, 5, 1, num_elites=2, num_old_tasks=3) == 20
    # non-elitist ignores elites: floor(200 / (5 + 3))
    assert budget.candidate_count(200, 3, 5, 1, 4, 12, elitist=False) == 25
    # eachTest 2 rounds n_old + T_new up: floor((100 + 1 * 6) / max(5 + 4, 8)) = 11
    assert budget.candidate_count(100, 2, 5, 2, 1, 6, 1) == 11


def test_round_up_to_multiple():
    assert [budget.round_up_to_multiple(v, 3) for v in (0, 1, 3, 4, 6)] == [0, 3, 3, 6, 6]


def test_the_first_test_must_be_affordable():
    # elitist: (N_j - n_el) mu + n_el min(T_new, mu) <= B_j; (20 - 4) * 5 + 4 * 1 = 84
    assert budget.first_test_affordable(20, 4, 5, 1, 84)
    assert not budget.first_test_affordable(20, 4, 5, 1, 83)
    assert budget.first_test_affordable(10, 0, 5, 1, 50, elitist=False)
    assert not budget.first_test_affordable(10, 0, 5, 1, 49, elitist=False)


def test_minimum_budget_examples_of_the_facts():
    # d=5: N_min = N_iter = 4: (4+1) * 4 * (5 + 1 + 3 * 1) = 180
    assert budget.minimum_budget(5, 5, 1) == 180
    # d=50: N = 7 > 5: (7+1) * 7 * (5 + 1 + 2 * 1 + 5 * 1) = 728
    assert budget.minimum_budget(50, 5, 1) == 728
    # non-elitist d=5: 5 * 4 * (5 + 5) = 200
    assert budget.minimum_budget(5, 5, 1, elitist=False) == 200
    # fixed nbIterations = 2 and minNbSurvival = 3: 4 * 2 * (5 + 1 + 1) = 56
    assert budget.minimum_budget(5, 5, 1, num_iterations=2, min_survivors=3) == 56


def test_a_budget_below_the_minimum_is_refused_stating_the_minimum():
    budget.check_budget(180, 180)
    with pytest.raises(budget.BudgetError, match='budget of 179 runs is below the minimum of 180'):
        budget.check_budget(179, 180)


def test_tasks_generated_up_front():
    assert budget.task_count(500, 4) == 125
    assert budget.task_count(501, 4) == 126


def test_model_factors():
    # d=5, N_new about 16: factor 16^(-1/5) = 0.574
    assert budget.sd_shrink_factor(16, 5) == pytest.approx(0.5743, abs=1e-4)
    assert budget.probability_cap(5) == pytest.approx(0.2 ** 0.2)
    assert budget.probability_cap(1) == pytest.approx(0.2)
