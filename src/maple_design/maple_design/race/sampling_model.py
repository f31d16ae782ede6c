"""The per-elite sampling model of irace 3.5: initialise, update, soft restart (R/model.R).

irace 3.5's model: one entry per elite and parameter. Numerical and ordinal
parameters hold `(sd, last_value)`, categorical ones a probability vector. Units of `sd`:
parameter units for plain integer/real parameters, the [0, 1]-normalised log scale for `,log`
ones, a fraction of the current range for dependent domains, and level indices for ordinals.
`last_value` is the parameter value (the 0-based level index for ordinals).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Union

from maple_design.race.budget import probability_cap, sd_shrink_factor
from maple_design.race.candidates import Candidate
from maple_design.race.parameter_space import (
    Categorical,
    is_dependent,
    Ordinal,
    Parameter,
    ParameterSpace,
    Value,
)

RESTART_KEEP = 0.9  # soft restart: p <- 0.9 p + 0.1 max(p)


@dataclass(frozen=True)
class NumericEntry:
    """Model entry of an integer, real or ordinal parameter (units: module docstring)."""

    sd: float
    last_value: float | None


@dataclass(frozen=True)
class CategoricalEntry:
    """Model entry of a categorical parameter: one probability per level, summing to 1."""

    probabilities: tuple[float, ...]


Entry = Union[NumericEntry, CategoricalEntry]


@dataclass(frozen=True)
class SamplingModel:
    """The model: for each elite id, one entry per parameter (in the space's order).

    Attributes:
        entries: elite id -> entries, read-only.
    """

    entries: Mapping[int, tuple[Entry, ...]]

    def __post_init__(self) -> None:
        """Freeze the mapping."""
        object.__setattr__(self, 'entries', MappingProxyType(dict(self.entries)))

    def entry_of(self, candidate: Candidate) -> tuple[Entry, ...]:
        """The candidate's own entries, or its parent's when it has none yet (a new elite).

        Raises:
            KeyError: if neither the candidate nor its parent has entries.
        """
        if candidate.id in self.entries:
            return self.entries[candidate.id]
        if candidate.parent is not None and candidate.parent in self.entries:
            return self.entries[candidate.parent]
        raise KeyError(f'no model entry for candidate {candidate.id} or its parent')


def initial_sd(parameter: Parameter) -> float:
    """The sd of a fresh entry: (upper-lower)/2; 0.5 for log or dependent; (K-1)/2 for ordinals."""
    if isinstance(parameter, Ordinal):
        return (len(parameter.values) - 1) / 2.0
    if parameter.log or is_dependent(parameter):  # type: ignore[union-attr]
        return 0.5
    return (float(parameter.upper) - float(parameter.lower)) / 2.0  # type: ignore[union-attr]


def model_value(parameter: Parameter, value: Value) -> float | None:
    """The value as the model stores it: the level index for ordinals, else the number."""
    if value is None:
        return None
    if isinstance(parameter, Ordinal):
        return float(parameter.values.index(value))  # type: ignore[arg-type]
    return float(value)  # type: ignore[arg-type]


def initial_entry(parameter: Parameter, value: Value) -> Entry:
    """A fresh entry (initialiseModel): uniform probabilities, or (initial sd, value)."""
    if isinstance(parameter, Categorical):
        count = len(parameter.values)
        return CategoricalEntry(tuple(1.0 / count for _ in range(count)))
    return NumericEntry(initial_sd(parameter), model_value(parameter, value))


def initialise_model(space: ParameterSpace, elites: Iterable[Candidate]) -> SamplingModel:
    """The model after the first race: a fresh entry per elite and parameter."""
    return SamplingModel({
        elite.id: tuple(initial_entry(p, elite.configuration[p.name]) for p in space.parameters)
        for elite in elites})


def _normalised(probabilities: Sequence[float]) -> tuple[float, ...]:
    total = sum(probabilities)
    return tuple(p / total for p in probabilities)


def updated_probabilities(entry: CategoricalEntry, chosen: int, iteration: int,
                          num_iterations: int, cap: float | None) -> CategoricalEntry:
    """`p(v) <- p(v)(1 - (j-1)/N_iter) + [v = v*](j-1)/N_iter`, normalised, capped if elitist.

    Args:
        entry: the current probabilities.
        chosen: index of the elite's level v*.
        iteration: j.
        num_iterations: the current N_iter.
        cap: 0.2^(1/d) in elitist mode, else None.
    """
    step = (iteration - 1) / num_iterations
    moved = [p * (1.0 - step) + (step if i == chosen else 0.0)
             for i, p in enumerate(entry.probabilities)]
    if cap is not None:
        moved = [min(p, cap) for p in _normalised(moved)]
    return CategoricalEntry(_normalised(moved))


@dataclass(frozen=True)
class UpdateContext:
    """What `update_model` needs to know about the iteration.

    Attributes:
        iteration: j (>= 2). num_iterations: current N_iter. num_new: N_new of this iteration.
        num_variables: d. elitist: whether to cap categorical probabilities.
    """

    iteration: int
    num_iterations: int
    num_new: int
    num_variables: int
    elitist: bool = True


def _update_entry(parameter: Parameter, entry: Entry, value: Value,
                  context: UpdateContext) -> Entry:
    if isinstance(entry, CategoricalEntry):
        if value is None:
            return entry
        cap = probability_cap(context.num_variables) if context.elitist else None
        chosen = parameter.values.index(value)  # type: ignore[union-attr]
        return updated_probabilities(entry, chosen, context.iteration, context.num_iterations,
                                     cap)
    shrunk = entry.sd * sd_shrink_factor(context.num_new, context.num_variables)
    last = model_value(parameter, value)
    return NumericEntry(shrunk, entry.last_value if last is None else last)


def update_model(space: ParameterSpace, model: SamplingModel, elites: Sequence[Candidate],
                 context: UpdateContext) -> SamplingModel:
    """The model at the start of iteration j >= 2 (updateModel), for the current elites only.

    A surviving elite updates its own entries; a new elite starts from its parent's.

    Returns:
        A new model with entries for exactly `elites`.
    """
    entries = {}
    for elite in elites:
        base = model.entry_of(elite)
        entries[elite.id] = tuple(
            _update_entry(p, e, elite.configuration[p.name], context)
            for p, e in zip(space.parameters, base, strict=True))
    return SamplingModel(entries)


def _restart_entry(parameter: Parameter, entry: Entry, num_new: int,
                   num_variables: int) -> Entry:
    if isinstance(entry, CategoricalEntry):
        top = max(entry.probabilities)
        return CategoricalEntry(_normalised(
            [RESTART_KEEP * p + (1.0 - RESTART_KEEP) * top for p in entry.probabilities]))
    grown = entry.sd * num_new ** (2.0 / num_variables)
    ceiling = initial_sd(parameter) * sd_shrink_factor(num_new, num_variables)
    return NumericEntry(min(grown, ceiling), entry.last_value)


def restart_model(space: ParameterSpace, model: SamplingModel, ids: Iterable[int],
                  num_new: int) -> SamplingModel:
    """Soft restart (restartModel) of the entries of `ids`.

    Categorical `p <- 0.9 p + 0.1 max(p)`, renormalised; numerical and ordinal
    `sd <- min(sd N_new^(2/d), sd_init (1/N_new)^(1/d))`.

    Args:
        space: the space.
        model: the model to restart.
        ids: elite ids whose entries are reset (for a similar new configuration, its parent).
        num_new: N_new of this iteration.
    """
    d = space.num_variables
    entries = dict(model.entries)
    for elite_id in sorted(set(ids)):
        entries[elite_id] = tuple(_restart_entry(p, e, num_new, d)
                                  for p, e in zip(space.parameters, entries[elite_id],
                                                  strict=True))
    return SamplingModel(entries)
