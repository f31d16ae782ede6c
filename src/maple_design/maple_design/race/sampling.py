"""Sample configurations uniformly or from the model, respecting conditions and forbidden rules.

irace 3.5 `sampleUniform` / `sampleModel` (docs/reference-model.md, "The race"). Parameters are
visited parents first; an inactive parameter is None. Reals are rounded to the space's digits;
integers are the floor of a draw on [lower, upper + 1] (clamped); ordinals the floor of a draw
on [0, K] in index units; `,log` parameters are drawn on the [0, 1]-normalised log scale. A
configuration that is forbidden (or equals an excluded one) is drawn again, up to 100 times.

The truncated normal is drawn by inversion of its CDF (one uniform per draw) rather than by
Robert's rejection sampler: the distribution is the same and the number of draws is fixed.

Keyed randomness: `uniform(seed, Stream.RACE_SAMPLING, robot=candidate id, step=iteration,
draw=(round * MAX_TRIES + attempt) * (1 + P) + slot)`, where P is the number of parameters,
`round` is 0 for the first sampling of an iteration and 1 for the re-sampling after a soft
restart, `attempt` counts forbidden re-draws, slot 0 chooses the parent and slot 1 + i draws
parameter i (in file order).
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass
import math
from typing import Optional

import numpy as np
from numpy.typing import NDArray
from scipy import special

from maple_controller.randomness import Stream, uniform
from maple_design.race.candidates import Candidate
from maple_design.race.parameter_space import (
    Configuration,
    Integer,
    is_dependent,
    Levelled,
    Ordinal,
    Parameter,
    ParameterSpace,
    Real,
    Value,
)
from maple_design.race.sampling_model import CategoricalEntry, Entry, NumericEntry, SamplingModel

MAX_TRIES = 100
_Picker = Callable[[int, Parameter, dict[str, Value]], Value]
_Attempt = Callable[[NDArray[np.float64]], tuple[dict[str, Value], Optional[int]]]


class SamplingError(RuntimeError):
    """No allowed configuration after MAX_TRIES draws (irace stops with an error too)."""


@dataclass(frozen=True)
class DrawKey:
    """The keys of one configuration's draws (see the module docstring).

    Attributes:
        seed: run seed. candidate: candidate id. iteration: j. round: 0, or 1 after a restart.
    """

    seed: int
    candidate: int
    iteration: int
    round: int = 0

    def uniforms(self, attempt: int, count: int) -> NDArray[np.float64]:
        """(count,) float64 uniforms in [0, 1) for one attempt."""
        first = (self.round * MAX_TRIES + attempt) * count
        return uniform(self.seed, Stream.RACE_SAMPLING, self.candidate, self.iteration,
                       first + np.arange(count))


def truncated_normal(mean: float, sd: float, lower: float, upper: float, u: float) -> float:
    """The u-quantile of Normal(mean, sd) truncated to [lower, upper].

    Computed in log space on the lower tail (mirrored when the interval is right of the mean),
    so intervals far in a tail stay accurate.
    """
    if sd <= 0.0 or lower >= upper:
        return min(max(mean, lower), upper)
    a, b = (lower - mean) / sd, (upper - mean) / sd
    if a > 0.0:
        return mean - sd * _standard_truncated(-b, -a, 1.0 - u)
    return mean + sd * _standard_truncated(a, b, u)


def _standard_truncated(a: float, b: float, u: float) -> float:
    log_a, log_b = float(special.log_ndtr(a)), float(special.log_ndtr(b))
    log_p = log_b + math.log(u + (1.0 - u) * math.exp(log_a - log_b))
    return min(max(float(special.ndtri_exp(log_p)), a), b)


def select_parent(elites: Sequence[Candidate], u: float) -> Candidate:
    """Draw a parent with weight (Ne - r + 1) / (Ne (Ne + 1) / 2) for rank r (elites ranked)."""
    count = len(elites)
    target = u * count * (count + 1) / 2.0
    cumulative = 0
    for rank, elite in enumerate(elites, start=1):
        cumulative += count - rank + 1
        if target < cumulative:
            return elite
    return elites[-1]


def _round_real(value: float, lower: float, upper: float, digits: int) -> float:
    return min(max(round(value, digits), lower), upper)


def _from_unit(parameter: Integer | Real, z: float, lower: float, upper: float,
               digits: int) -> int | float:
    """Map z in [0, 1] (linear or log scale) into the domain, floored for integers."""
    top = upper + 1.0 if isinstance(parameter, Integer) else upper
    if parameter.log:
        value = math.exp(math.log(lower) + z * (math.log(top) - math.log(lower)))
    else:
        value = lower + z * (top - lower)
    if isinstance(parameter, Integer):
        return int(min(max(math.floor(value), lower), upper))
    return _round_real(value, lower, upper, digits)


def _to_unit(parameter: Integer | Real, mean: float, lower: float, upper: float) -> float:
    """Inverse of `_from_unit` for a model mean (integers shifted by +0.5 first)."""
    shift, top = (0.5, upper + 1.0) if isinstance(parameter, Integer) else (0.0, upper)
    if top <= lower:
        return 0.0
    if parameter.log:
        return (math.log(mean + shift) - math.log(lower)) / (math.log(top) - math.log(lower))
    return (mean + shift - lower) / (top - lower)


def uniform_value(space: ParameterSpace, parameter: Parameter, values: dict[str, Value],
                  u: float) -> Value:
    """A uniform value of an active parameter (`sampleUniform`)."""
    if isinstance(parameter, Levelled):
        return parameter.values[min(int(u * len(parameter.values)), len(parameter.values) - 1)]
    lower, upper = space.bounds(parameter, values)
    return _from_unit(parameter, u, lower, upper, space.digits)


def model_value(space: ParameterSpace, parameter: Parameter, entry: Entry, parent: Value,
                values: dict[str, Value], u: float) -> Value:
    """A value of an active parameter drawn around the parent (`sampleModel`, irace 3.5)."""
    if isinstance(entry, CategoricalEntry):
        cumulative = np.cumsum(entry.probabilities)
        index = int(np.searchsorted(cumulative, u * cumulative[-1], side='right'))
        return parameter.values[min(index, len(parameter.values) - 1)]  # type: ignore[union-attr]
    if isinstance(parameter, Ordinal):
        return _ordinal_value(parameter, entry, parent, u)
    return _numerical_value(space, parameter, entry, parent, values, u)  # type: ignore[arg-type]


def _ordinal_value(parameter: Ordinal, entry: NumericEntry, parent: Value, u: float) -> str:
    count = len(parameter.values)
    mean = parameter.values.index(parent) if parent is not None else entry.last_value
    if mean is None:
        return parameter.values[min(int(u * count), count - 1)]
    index = math.floor(truncated_normal(mean + 0.5, entry.sd, 0.0, float(count), u))
    return parameter.values[min(index, count - 1)]


def _numerical_value(space: ParameterSpace, parameter: Integer | Real, entry: NumericEntry,
                     parent: Value, values: dict[str, Value], u: float) -> int | float:
    lower, upper = space.bounds(parameter, values)
    mean = float(parent) if parent is not None else entry.last_value
    dependent = is_dependent(parameter)
    if mean is None or (dependent and not lower <= mean <= upper):
        return _from_unit(parameter, u, lower, upper, space.digits)
    if parameter.log or dependent:  # sd in units of the [0, 1]-normalised domain
        z = truncated_normal(_to_unit(parameter, mean, lower, upper), entry.sd, 0.0, 1.0, u)
        return _from_unit(parameter, z, lower, upper, space.digits)
    if isinstance(parameter, Integer):
        drawn = truncated_normal(mean + 0.5, entry.sd, lower, upper + 1.0, u)
        return int(min(math.floor(drawn), upper))
    drawn = truncated_normal(mean, entry.sd, lower, upper, u)
    return _round_real(drawn, lower, upper, space.digits)


def _fill(space: ParameterSpace, pick: _Picker) -> dict[str, Value]:
    """Visit parameters parents first; `pick(i, parameter, partial)` gives active values."""
    values: dict[str, Value] = dict.fromkeys(space.names)
    for i in space.order:
        parameter = space.parameters[i]
        if space.is_active(parameter, values):
            values[parameter.name] = pick(i, parameter, values)
    return values


def _first_allowed(space: ParameterSpace, key: DrawKey, excluded: Collection[Configuration],
                   attempt_values: _Attempt) -> tuple[Configuration, int | None]:
    width = 1 + len(space.parameters)
    for attempt in range(MAX_TRIES):
        draws = key.uniforms(attempt, width)
        values, parent = attempt_values(draws)
        config = Configuration(space.names, tuple(values[n] for n in space.names))
        if not space.is_forbidden(values) and config not in excluded:
            return config, parent
    raise SamplingError(f'candidate {key.candidate}: no configuration that is not forbidden '
                        f'after {MAX_TRIES} draws; check the forbidden rules')


def sample_uniform(space: ParameterSpace, count: int, first_id: int, seed: int,
                   iteration: int = 1, excluded: Collection[Configuration] = (),
                   round_index: int = 0) -> tuple[Candidate, ...]:
    """Sample `count` configurations uniformly (irace 3.5's first iteration).

    Args:
        space: the space.
        count: how many.
        first_id: id of the first; ids are consecutive.
        seed: run seed.
        iteration: j, a key of the draws.
        excluded: configurations never to return (rejected ones).
        round_index: the draw round (module docstring).

    Returns:
        The candidates, without parents.

    Raises:
        SamplingError: if MAX_TRIES draws of one configuration are all forbidden.
    """
    def attempt(draws: NDArray[np.float64]) -> tuple[dict[str, Value], int | None]:
        return _fill(space, lambda i, p, v: uniform_value(space, p, v, draws[1 + i])), None

    keys = [DrawKey(seed, first_id + offset, iteration, round_index) for offset in range(count)]
    return _candidates(space, keys, excluded, attempt)


def sample_from_model(space: ParameterSpace, model: SamplingModel, elites: Sequence[Candidate],
                      count: int, first_id: int, seed: int, iteration: int,
                      excluded: Collection[Configuration] = (),
                      round_index: int = 0) -> tuple[Candidate, ...]:
    """Sample `count` configurations from the model (irace 3.5 `sampleModel`).

    Each draws a parent among the ranked `elites` by rank weight, then every active parameter
    around the parent's value with the parent's model entry.

    Args:
        space: the space.
        model: entries for every elite.
        elites: ranked, best first.
        count: how many.
        first_id: id of the first; ids are consecutive.
        seed: run seed.
        iteration: j, a key of the draws.
        excluded: configurations never to return (rejected ones).
        round_index: the draw round (module docstring).

    Returns:
        The candidates, each with its parent's id.

    Raises:
        SamplingError: if MAX_TRIES draws of one configuration are all forbidden.
    """
    def attempt(draws: NDArray[np.float64]) -> tuple[dict[str, Value], int | None]:
        parent = select_parent(elites, float(draws[0]))
        entries = model.entries[parent.id]
        return _fill(space, lambda i, p, v: model_value(
            space, p, entries[i], parent.configuration[p.name], v, float(draws[1 + i]))), parent.id

    keys = [DrawKey(seed, first_id + offset, iteration, round_index) for offset in range(count)]
    return _candidates(space, keys, excluded, attempt)


def _candidates(space: ParameterSpace, keys: Sequence[DrawKey],
                excluded: Collection[Configuration], attempt: _Attempt) -> tuple[Candidate, ...]:
    """The first allowed configuration `attempt` draws for each key, as `key.candidate`."""
    candidates = []
    for key in keys:
        config, parent = _first_allowed(space, key, excluded, attempt)
        candidates.append(Candidate(key.candidate, config, parent, key.iteration))
    return tuple(candidates)


def _similar(space: ParameterSpace, first: Configuration, second: Configuration,
             threshold: float) -> bool:
    """The similarConfigurations test of irace for one pair (NA never matches a value)."""
    values = first.as_dict()
    for parameter, x, y in zip(space.parameters, first.values, second.values, strict=True):
        if x is None or y is None or isinstance(parameter, Levelled):
            if x != y:
                return False
            continue
        lower, upper = space.bounds(parameter, values)  # type: ignore[arg-type]
        span = upper - lower
        if (abs(x - y) / span if span > 0 else abs(x - y)) > threshold:  # type: ignore[operator]
            return False
    return True


def similar_candidates(space: ParameterSpace, candidates: Sequence[Candidate],
                       threshold: float) -> tuple[Candidate, ...]:
    """Candidates that are near-duplicates of another one (soft restart trigger).

    Two are similar when categorical and ordinal values (and inactivity) are equal and every
    numerical value differs by at most `threshold` times the domain's range.

    Returns:
        Every candidate involved in at least one similar pair, in input order.
    """
    similar = set()
    for i, first in enumerate(candidates):
        for second in candidates[i + 1:]:
            if _similar(space, first.configuration, second.configuration, threshold):
                similar.update((first.id, second.id))
    return tuple(c for c in candidates if c.id in similar)
