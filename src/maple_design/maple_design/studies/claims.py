"""Every comparison the paper states, as values: which boxes it compares and what it found.

A side is a box of a study's figure: a method (or the dummy) on a mission at one of the
paper's budgets, assessed in simulation or in pseudo-reality. Each claim quotes where the
paper states it (Results of Studies 1-3 and the Conclusions' finding A); the report tests
every claim whose two boxes the study ran, and says which ones the scale did not run.
"""

from __future__ import annotations

from dataclasses import dataclass
import itertools
from types import MappingProxyType

from maple_design.studies.plans import PAPER_BUDGET, PSEUDO_REALITY, SIMULATION
from maple_design.studies.statistics import Outcome

DUMMY = 'dummy'

BETTER, WORSE, SAME = Outcome.BETTER, Outcome.WORSE, Outcome.NO_DIFFERENCE


@dataclass(frozen=True)
class Side:
    """One box: a method on a mission, at a paper budget, in an environment.

    Attributes:
        method: a method name, or 'dummy'.
        mission: the mission.
        paper_budget: the paper's budget of the cell (None for the dummy).
        environment: SIMULATION or PSEUDO_REALITY.
    """

    method: str
    mission: str
    paper_budget: int | None
    environment: str = SIMULATION

    def label(self) -> str:
        """A short name for tables: `maple 5k (pseudo-reality)`."""
        budget = '' if self.paper_budget is None else f' {_budget_label(self.paper_budget)}'
        where = '' if self.environment == SIMULATION else f' ({self.environment})'
        return f'{self.method}{budget}{where}'


@dataclass(frozen=True)
class Claim:
    """A comparison the paper states: A is `expected` than / as B.

    Attributes:
        study: 1, 2 or 3.
        a: the first box.
        b: the second box.
        expected: what the paper found for A against B.
        source: where the paper says it.
    """

    study: int
    a: Side
    b: Side
    expected: Outcome
    source: str

    def key(self) -> tuple[str, str, str]:
        """(mission, A, B) by the boxes' labels: what names a claim across studies."""
        return self.a.mission, self.a.label(), self.b.label()


REFERENCE_PIPELINE = MappingProxyType({
    ('aggregation', 'maple 1k', 'chocolate 1k'):
        'irace 3.5 with ARGoS3, the reference pipeline, at about 1 000 runs designs Chocolate '
        'at a median of 0.50 and Maple at 0.40 (3 designs each, 30 seeds): the reverse of the '
        "paper's, whose older irace ran these small budgets otherwise",
})
"""What the reference pipeline (ARGoS3-AutoMoDe with irace 3.5) gives on a claim's point,
where it has been measured: the report shows it beside a claim we do not reproduce."""


def _budget_label(budget: int) -> str:
    return f'{budget / 1000:g}k' if budget >= 1000 else str(budget)


def _pairs(study: int, mission: str, items: list[tuple[str, str, Outcome]], source: str,
           budget: int | None = PAPER_BUDGET, environment: str = SIMULATION) -> list[Claim]:
    def side(method: str) -> Side:
        return Side(method, mission, None if method == DUMMY else budget,
                    SIMULATION if method == DUMMY else environment)
    return [Claim(study, side(a), side(b), outcome, source) for a, b, outcome in items]


def _study1(mission: str, sim: list[tuple[str, str, Outcome]],
            reality: list[tuple[str, str, Outcome]]) -> list[Claim]:
    source = f'Study 1, {mission.upper()}'
    drops = [] if mission != 'foraging' else [
        Claim(1, Side(m, mission, PAPER_BUDGET), Side(m, mission, PAPER_BUDGET, PSEUDO_REALITY),
              BETTER, f'{source}: "the performance of all three methods drops significantly"')
        for m in ('maple', 'chocolate', 'evostick')]
    beats_dummy = [(m, DUMMY, BETTER) for m in ('maple', 'chocolate', 'evostick')]
    return (_pairs(1, mission, sim + beats_dummy, f'{source}, simulation')
            + _pairs(1, mission, reality, f'{source}, reality', environment=PSEUDO_REALITY)
            + _pairs(1, mission, [('maple', 'chocolate', SAME)],
                     'Conclusions (A): "Maple and Chocolate performed similarly"',
                     environment=PSEUDO_REALITY) + drops)


def study1_claims() -> list[Claim]:
    """Study 1 (Fig. 4): simulation and reality, 50k runs."""
    return (_study1('foraging',
                    [('maple', 'chocolate', SAME), ('maple', 'evostick', SAME),
                     ('chocolate', 'evostick', SAME)],
                    [('evostick', 'maple', WORSE), ('evostick', 'chocolate', WORSE)])
            + _study1('aggregation',
                      [('evostick', 'maple', BETTER), ('evostick', 'chocolate', BETTER),
                       ('maple', 'chocolate', SAME)],
                      [('maple', 'evostick', BETTER), ('chocolate', 'evostick', BETTER)]))


def _cell(method: str, mission: str, budget: int | None) -> Side:
    return Side(method, mission, None if method == DUMMY else budget)


def _budget_claims(mission: str, items: list[tuple[str, int | None, str, int | None, Outcome]],
                   source: str) -> list[Claim]:
    return [Claim(2, _cell(a, mission, ka), _cell(b, mission, kb), outcome, source)
            for a, ka, b, kb, outcome in items]


def study2_claims() -> list[Claim]:
    """Study 2 (Fig. 5): Maple and Chocolate across budgets."""
    m, c, d = 'maple', 'chocolate', DUMMY
    foraging = [(m, 5000, m, 1000, BETTER), (m, 200000, m, 50000, BETTER),
                (c, 10000, c, 5000, BETTER), (c, 50000, c, 10000, BETTER),
                (c, 200000, c, 50000, BETTER), (m, 500, c, 500, SAME), (m, 1000, c, 1000, SAME),
                (m, 500, d, None, SAME), (c, 500, d, None, SAME), (m, 1000, d, None, SAME),
                (c, 1000, d, None, SAME), (m, 5000, c, 5000, BETTER), (c, 5000, d, None, SAME),
                (c, 200000, m, 200000, BETTER), (c, 200000, m, 5000, BETTER),
                (c, 50000, m, 5000, SAME)]
    aggregation = [(c, 10000, d, None, BETTER), (c, 5000, d, None, SAME),
                   (m, 1000, d, None, BETTER), (m, 500, d, None, SAME),
                   (m, 1000, c, 1000, BETTER), (m, 5000, c, 5000, BETTER),
                   (m, 10000, c, 10000, SAME), (m, 50000, c, 50000, SAME),
                   (m, 200000, c, 200000, SAME)]
    return (_budget_claims('foraging', foraging, 'Study 2, FORAGING')
            + _budget_claims('aggregation', aggregation, 'Study 2, AGGREGATION'))


def study3_claims() -> list[Claim]:
    """Study 3 (Fig. 7): Maple and its variants, 50k runs."""
    good = ('maple', 'maple-nd', 'maple-cacc')
    poor = ('maple-icfn', 'maple-fl', 'maple-sp', DUMMY)
    foraging = ([('maple', 'maple-nd', SAME), ('maple', 'maple-cacc', SAME),
                 ('maple-nd', 'maple-cacc', SAME)]
                + [(a, b, BETTER) for a, b in itertools.product(good, poor)]
                + [('maple-icfn', 'maple-fl', SAME), ('maple-icfn', DUMMY, SAME),
                   ('maple-fl', DUMMY, SAME)])
    aggregation = ([('maple-icfn', 'maple', BETTER), ('maple', 'maple-fl', SAME),
                    ('maple', 'maple-nd', SAME), ('maple', 'maple-sp', SAME),
                    ('maple', 'maple-cacc', BETTER)]
                   + [(m, DUMMY, BETTER) for m in ('maple', 'maple-icfn', 'maple-nd',
                                                   'maple-fl', 'maple-cacc', 'maple-sp')])
    return (_pairs(3, 'foraging', foraging, 'Study 3, FORAGING')
            + _pairs(3, 'aggregation', aggregation, 'Study 3, AGGREGATION'))


def paper_claims(study: int) -> list[Claim]:
    """Return every comparison the paper states for `study` (1, 2 or 3)."""
    return {1: study1_claims, 2: study2_claims, 3: study3_claims}[study]()
