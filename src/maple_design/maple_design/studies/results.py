"""A study's boxes: every assessment score of its designs, grouped as the paper's figures are.

A box is a `claims.Side` (method, mission, paper budget, environment). It holds, per design
of its cell, the mean of the design's assessment runs, or every run when the scale pools them
(`ScaleSettings.pooled`); the dummy's box holds its assessment runs in blocks of the same size,
so that it has as many points as a cell has designs. Scores are read from the units' records
alone, so the same records give the same boxes on any machine.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from maple_design.studies.claims import DUMMY, Side
from maple_design.studies.plans import DesignPlan, SIMULATION, StudyPlan
from maple_design.studies.records import UnitRecord
from maple_design.studies.units import unit_of, UnitKey


@dataclass(frozen=True)
class StudyResults:
    """The boxes of a study and what is missing from them.

    Attributes:
        plan: the plan.
        boxes: (side, scores) pairs in figure order; a box of no complete design is absent.
        incomplete: names of the units not recorded yet.
        designs: (recorded, planned) designs, dummies included, of the plan.
    """

    plan: StudyPlan
    boxes: tuple[tuple[Side, tuple[float, ...]], ...]
    incomplete: tuple[str, ...]
    designs: tuple[int, int] = (0, 0)

    def box(self, side: Side) -> tuple[float, ...] | None:
        """Return the scores of `side`, or None if the study has no such box."""
        return dict(self.boxes).get(side)

    def dummy_median(self, mission: str) -> float | None:
        """Return the median of the mission's dummy in simulation, or None."""
        scores = self.box(Side(DUMMY, mission, None))
        return None if not scores else float(np.median(scores))


def side_of(design: DesignPlan, environment: str) -> Side:
    """Return the box a design's assessment in `environment` belongs to."""
    if design.method == DUMMY:
        return Side(DUMMY, design.mission, None)
    return Side(design.method, design.mission, design.paper_budget, environment)


def _points(plan: StudyPlan, design: DesignPlan, scores: list[float]) -> list[float]:
    if plan.settings.pooled:
        return list(scores)
    size = plan.settings.assessment_runs
    return [float(np.mean(scores[k:k + size])) for k in range(0, len(scores), size)]


def collect_results(plan: StudyPlan, records: Mapping[UnitKey, UnitRecord]) -> StudyResults:
    """Return the boxes of `plan` from the records of its units (absent ones: incomplete)."""
    boxes: dict[Side, list[float]] = {}
    incomplete, planned = [], 0
    for design in (*plan.dummies, *plan.designs):
        if design.skipped:
            continue
        planned += 1
        unit = unit_of(plan, design)
        record = records.get(unit.key)
        if record is None:
            incomplete.append(unit.key.name)
            continue
        environments = (SIMULATION,) if design.method == DUMMY else plan.environments
        for environment in environments:
            boxes.setdefault(side_of(design, environment), []).extend(
                _points(plan, design, list(record.assessment[environment].scores)))
    ordered = tuple((side, tuple(scores)) for side, scores in boxes.items())
    return StudyResults(plan, ordered, tuple(incomplete), (planned - len(incomplete), planned))
