"""Uniform and model sampling, the model's update and restart, and keyed determinism."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from maple_design.race.budget import probability_cap
from maple_design.race.candidates import Candidate
from maple_design.race.expressions import Expression
from maple_design.race.parameter_space import (
    Categorical,
    Configuration,
    Integer,
    Ordinal,
    ParameterSpace,
    Real,
)
from maple_design.race.sampling import (
    DrawKey,
    sample_from_model,
    sample_uniform,
    SamplingError,
    select_parent,
    similar_candidates,
    truncated_normal,
)
from maple_design.race.sampling_model import (
    CategoricalEntry,
    initial_sd,
    initialise_model,
    NumericEntry,
    restart_model,
    update_model,
    UpdateContext,
    updated_probabilities,
)


def space():
    return ParameterSpace((
        Categorical('algo', '--algo ', ('a', 'b', 'c')),
        Ordinal('level', '--level ', ('low', 'mid', 'high')),
        Integer('n', '--n ', 1, 10),
        Integer('k', '--k ', 0, Expression.parse('n-2'), condition=Expression.parse('n > 2')),
        Real('x', '--x ', -1, 1),
        Real('rate', '--rate ', 0.01, 100, log=True, condition=Expression.parse('algo == "b"')),
    ), forbidden=(Expression.parse('algo == "c" & n > 8'),), digits=2)


def test_uniform_samples_respect_conditions_domains_digits_and_forbidden_rules():
    s = space()
    candidates = sample_uniform(s, 300, 1, seed=7)
    assert [c.id for c in candidates] == list(range(1, 301))
    for c in candidates:
        s.validate(c.configuration)  # raises on any inactive/active/domain/forbidden fault
        x, rate = c.configuration['x'], c.configuration['rate']
        assert round(x, 2) == x and (rate is None or round(rate, 2) == rate)
    ns = [c.configuration['n'] for c in candidates]
    assert set(ns) == set(range(1, 11))  # floor of U[1, 11): every integer, upper included
    assert {c.configuration['level'] for c in candidates} == {'low', 'mid', 'high'}


def test_log_scale_uniform_sampling_is_uniform_in_log_space():
    s = ParameterSpace((Real('rate', '', 0.01, 100, log=True),), digits=4)
    rates = [c.configuration['rate'] for c in sample_uniform(s, 400, 1, seed=3)]
    below_one = np.mean(np.array(rates) < 1.0)
    assert 0.4 < below_one < 0.6  # half of [log 0.01, log 100] lies below 1


def test_sampling_is_keyed_by_seed_candidate_and_iteration_only():
    s = space()
    whole = sample_uniform(s, 10, 1, seed=5)
    tail = sample_uniform(s, 5, 6, seed=5)
    assert whole[5:] == tail
    assert sample_uniform(s, 10, 1, seed=6) != whole
    assert sample_uniform(s, 10, 1, seed=5, iteration=2) != whole
    assert DrawKey(5, 3, 1, 1).uniforms(0, 4).tolist() != DrawKey(5, 3, 1, 0).uniforms(0, 4
                                                                                       ).tolist()


def test_an_impossible_space_raises_after_100_tries():
    s = ParameterSpace((Integer('n', '', 1, 3),), forbidden=(Expression.parse('n > 0'),))
    with pytest.raises(SamplingError, match='after 100 draws'):
        sample_uniform(s, 1, 1, seed=1)


def test_excluded_configurations_are_never_returned():
    s = ParameterSpace((Integer('n', '', 1, 2),))
    excluded = {Configuration(('n',), (1,))}
    assert {c.configuration['n'] for c in sample_uniform(s, 20, 1, 2, excluded=excluded)} == {2}


@pytest.mark.parametrize('mean, sd, lower, upper', [
    (0.0, 1.0, -1.0, 2.0), (5.0, 0.5, 0.0, 1.0), (-3.0, 0.2, 0.0, 10.0), (0.3, 10.0, 0.0, 1.0)])
def test_the_truncated_normal_has_the_right_quantiles(mean, sd, lower, upper):
    a, b = (lower - mean) / sd, (upper - mean) / sd
    for u in (0.0, 0.1, 0.5, 0.9, 0.999):
        expected = stats.truncnorm.ppf(u, a, b, loc=mean, scale=sd)
        assert truncated_normal(mean, sd, lower, upper, u) == pytest.approx(expected, abs=1e-7)


def test_parents_are_drawn_with_rank_weights():
    elites = tuple(Candidate(i, Configuration((), ()), None, 1) for i in (10, 11, 12, 13))
    # weights 0.4, 0.3, 0.2, 0.1: cumulative 0.4, 0.7, 0.9, 1
    picks = [select_parent(elites, u).id for u in (0.0, 0.39, 0.41, 0.69, 0.71, 0.89, 0.95)]
    assert picks == [10, 10, 11, 11, 12, 12, 13]


@pytest.mark.parametrize('count, weights', [
    (1, (1.0,)), (2, (2 / 3, 1 / 3)), (3, (0.5, 1 / 3, 1 / 6)), (4, (0.4, 0.3, 0.2, 0.1)),
    (5, (1 / 3, 4 / 15, 0.2, 2 / 15, 1 / 15))])
def test_parent_weights_are_linear_in_rank(count, weights):
    # w_r = (Ne - r + 1) / (Ne (Ne + 1) / 2): the share of u in [0, 1) that picks rank r.
    elites = tuple(Candidate(i, Configuration((), ()), None, 1) for i in range(count))
    grid = (np.arange(30_000) + 0.5) / 30_000
    picks = np.array([select_parent(elites, u).id for u in grid])
    shares = np.bincount(picks, minlength=count) / grid.size
    np.testing.assert_allclose(shares, weights, atol=1e-4)


def test_initial_model_entries():
    s = space()
    assert initial_sd(s.parameter('n')) == 4.5           # (10 - 1) / 2
    assert initial_sd(s.parameter('x')) == 1.0           # (1 - -1) / 2
    assert initial_sd(s.parameter('rate')) == 0.5        # log: half the normalised range
    assert initial_sd(s.parameter('k')) == 0.5           # dependent: half the current range
    assert initial_sd(s.parameter('level')) == 1.0       # (K - 1) / 2 = (3 - 1) / 2


def elite(s, values, ident=1, parent=None):
    return Candidate(ident, s.configuration(values), parent, 1)


def test_the_update_shrinks_sd_and_moves_probability_to_the_elites_value():
    s = space()
    e = elite(s, {'algo': 'b', 'level': 'mid', 'n': 4, 'k': 1, 'x': 0.5, 'rate': 1.0})
    model = initialise_model(s, (e,))
    d, n_new = s.num_variables, 20
    updated = update_model(s, model, (e,), UpdateContext(2, 4, n_new, d))
    factor = (1 / n_new) ** (1 / d)
    n_entry = updated.entries[1][s.position('n')]
    assert n_entry == NumericEntry(pytest.approx(4.5 * factor), 4.0)
    assert updated.entries[1][s.position('level')].last_value == 1.0  # index of 'mid'
    # categorical: p = 1/3 (1 - 1/4) + [v = b] 1/4 -> (0.25, 0.5, 0.25); cap 0.2^(1/6) = 0.76
    probabilities = updated.entries[1][s.position('algo')].probabilities
    assert probabilities == pytest.approx((0.25, 0.5, 0.25))


def test_categorical_probabilities_are_capped_in_elitist_mode():
    entry = CategoricalEntry((0.9, 0.05, 0.05))
    cap = probability_cap(5)  # 0.7248
    capped = updated_probabilities(entry, 0, 3, 4, cap).probabilities
    # (j - 1)/N_iter = 0.5: (0.95, 0.025, 0.025) -> min(., 0.7248) -> renormalised
    total = cap + 0.05
    assert capped == pytest.approx((cap / total, 0.025 / total, 0.025 / total))
    assert updated_probabilities(entry, 0, 3, 4, None).probabilities == pytest.approx(
        (0.95, 0.025, 0.025))


def test_an_inactive_value_keeps_probabilities_and_last_value_but_sd_still_shrinks():
    s = space()
    e = elite(s, {'algo': 'a', 'level': 'low', 'n': 2, 'k': None, 'x': 0.0, 'rate': None})
    model = initialise_model(s, (e,))
    before = model.entries[1][s.position('rate')]
    after = update_model(s, model, (e,), UpdateContext(2, 4, 10, 6)).entries[1][
        s.position('rate')]
    assert after.last_value == before.last_value is None
    assert after.sd == pytest.approx(0.5 * (1 / 10) ** (1 / 6))


def test_a_new_elite_inherits_its_parents_entries():
    s = space()
    parent = elite(s, {'algo': 'a', 'level': 'low', 'n': 2, 'k': None, 'x': 0.0, 'rate': None})
    child = elite(s, {'algo': 'a', 'level': 'low', 'n': 3, 'k': 1, 'x': 0.2, 'rate': None},
                  ident=7, parent=1)
    model = update_model(s, initialise_model(s, (parent,)), (parent,),
                         UpdateContext(2, 4, 10, 6))
    again = update_model(s, model, (child,), UpdateContext(3, 4, 10, 6))
    assert set(again.entries) == {7}
    factor = (1 / 10) ** (1 / 6)
    assert again.entries[7][s.position('n')].sd == pytest.approx(4.5 * factor ** 2)


def test_soft_restart_resets_probabilities_and_widens_sd_up_to_the_second_iteration_value():
    s = space()
    e = elite(s, {'algo': 'b', 'level': 'mid', 'n': 4, 'k': 1, 'x': 0.5, 'rate': 1.0})
    model = initialise_model(s, (e,))
    for j in (2, 3, 4, 5):
        model = update_model(s, model, (e,), UpdateContext(j, 5, 16, 6))
    restarted = restart_model(s, model, [1], 16)
    d, factor = 6, (1 / 16) ** (1 / 6)
    sd = restarted.entries[1][s.position('n')].sd
    assert sd == pytest.approx(min(4.5 * factor ** 4 * 16 ** (2 / d), 4.5 * factor))
    old = model.entries[1][s.position('algo')].probabilities
    new = restarted.entries[1][s.position('algo')].probabilities
    mixed = [0.9 * p + 0.1 * max(old) for p in old]
    assert new == pytest.approx(tuple(p / sum(mixed) for p in mixed))


def test_model_samples_stay_near_a_converged_parent():
    s = space()
    e = elite(s, {'algo': 'b', 'level': 'mid', 'n': 4, 'k': 1, 'x': 0.5, 'rate': 1.0})
    model = initialise_model(s, (e,))
    for j in range(2, 9):
        model = update_model(s, model, (e,), UpdateContext(j, 8, 200, 6))
    samples = sample_from_model(s, model, (e,), 50, 100, seed=1, iteration=8)
    for c in samples:
        s.validate(c.configuration)
        assert c.parent == 1
        assert abs(c.configuration['x'] - 0.5) < 0.3
    assert np.mean([c.configuration['n'] == 4 for c in samples]) > 0.5
    assert np.mean([c.configuration['algo'] == 'b' for c in samples]) > 0.5


def test_integer_model_sampling_is_the_floor_of_a_shifted_draw():
    # mean 4, tiny sd: TN(4.5, sd) on [1, 11) floors to 4 (not to 4 or 5 half of the time)
    s = ParameterSpace((Integer('n', '', 1, 10),))
    e = Candidate(1, s.configuration({'n': 4}), None, 1)
    model = initialise_model(s, (e,))
    model = type(model)({1: (NumericEntry(1e-6, 4.0),)})
    samples = sample_from_model(s, model, (e,), 20, 2, seed=3, iteration=2)
    assert {c.configuration['n'] for c in samples} == {4}
    top = Candidate(1, s.configuration({'n': 10}), None, 1)
    samples = sample_from_model(s, model, (top,), 20, 2, seed=3, iteration=2)
    assert {c.configuration['n'] for c in samples} == {10}  # the upper bound is reachable


def test_similar_candidates_are_found_relative_to_the_range():
    s = ParameterSpace((Real('x', '', 0, 100), Categorical('c', '', ('a', 'b'))), digits=2)

    def cand(ident, x, c):
        return Candidate(ident, s.configuration({'x': x, 'c': c}), None, 1)

    pool = (cand(1, 50.0, 'a'), cand(2, 50.02, 'a'), cand(3, 50.0, 'b'), cand(4, 52.0, 'a'))
    assert [c.id for c in similar_candidates(s, pool, 1e-4)] == []  # 0.02 / 100 > 1e-4
    assert [c.id for c in similar_candidates(s, pool, 3e-4)] == [1, 2]  # 3 differs in c
    assert [c.id for c in similar_candidates(s, pool, 0.03)] == [1, 2, 4]
