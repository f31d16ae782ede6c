"""The studies' box plots, drawn as the paper's Figs. 4, 5 and 7, dummy median dotted.

One panel per mission. Fig. 4 (Study 1): per method a gray box (simulation) and a white one
(pseudo-reality). Fig. 5 (Study 2): per budget a light gray box (Maple) and a dark gray one
(Chocolate). Fig. 7 (Study 3): one box per method. Every panel carries the median of the
mission's dummy (simulation) as a dotted horizontal line, whose artist id is
`DUMMY_LINE_ID` (also in the SVG).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

import matplotlib

matplotlib.use('Agg')
from matplotlib.figure import Figure  # noqa: E402 - after choosing the file-only backend
from matplotlib.patches import Patch  # noqa: E402

from maple_design.studies.claims import Side  # noqa: E402
from maple_design.studies.plans import PSEUDO_REALITY, SIMULATION  # noqa: E402
from maple_design.studies.results import StudyResults  # noqa: E402

DUMMY_LINE_ID = 'dummy-median'
SIM_GRAY, REALITY_WHITE = '0.6', 'white'
MAPLE_GRAY, CHOCOLATE_GRAY = '0.85', '0.45'
FIGURE_NUMBERS = MappingProxyType({1: 4, 2: 5, 3: 7})
"""The paper's figure of each study."""
SCORE_LABELS = MappingProxyType({'foraging': 'items delivered',
                                 'aggregation': 'fraction aggregated'})


@dataclass(frozen=True)
class Slot:
    """Where one box goes in a panel.

    Attributes:
        position: its x position.
        side: the box.
        color: its face colour.
    """

    position: float
    side: Side
    color: str


def _study1_slots(results: StudyResults, mission: str) -> list[Slot]:
    budget = results.plan.budgets[0][0]
    return [Slot(3 * i + k, Side(method, mission, budget, environment), color)
            for i, method in enumerate(results.plan.methods)
            for k, (environment, color) in enumerate(((SIMULATION, SIM_GRAY),
                                                      (PSEUDO_REALITY, REALITY_WHITE)))]


def _study2_slots(results: StudyResults, mission: str) -> list[Slot]:
    return [Slot(3 * j + k, Side(method, mission, paper_budget), color)
            for j, (paper_budget, _) in enumerate(results.plan.budgets)
            for k, (method, color) in enumerate((('maple', MAPLE_GRAY),
                                                 ('chocolate', CHOCOLATE_GRAY)))]


def _study3_slots(results: StudyResults, mission: str) -> list[Slot]:
    budget = results.plan.budgets[0][0]
    return [Slot(i, Side(method, mission, budget), SIM_GRAY)
            for i, method in enumerate(results.plan.methods)]


def slots(results: StudyResults, mission: str) -> list[Slot]:
    """Return the boxes of one mission's panel, in the paper's layout."""
    layout = {1: _study1_slots, 2: _study2_slots, 3: _study3_slots}[results.plan.study]
    return layout(results, mission)


def _ticks(results: StudyResults) -> tuple[list[float], list[str]]:
    plan = results.plan
    if plan.study == 1:
        return [3 * i + 0.5 for i in range(len(plan.methods))], list(plan.methods)
    if plan.study == 2:
        labels = [f'{run:g}\n(paper {paper:g})' for paper, run in plan.budgets]
        return [3 * j + 0.5 for j in range(len(plan.budgets))], labels
    return list(range(len(plan.methods))), [m.replace('maple-', '') for m in plan.methods]


def _legend(study: int) -> list[Patch]:
    if study == 1:
        return [Patch(facecolor=SIM_GRAY, edgecolor='black', label='simulation'),
                Patch(facecolor=REALITY_WHITE, edgecolor='black', label='pseudo-reality')]
    if study == 2:
        return [Patch(facecolor=MAPLE_GRAY, edgecolor='black', label='maple'),
                Patch(facecolor=CHOCOLATE_GRAY, edgecolor='black', label='chocolate')]
    return []


def _draw_panel(axes: object, results: StudyResults, mission: str) -> None:
    drawn = [(slot, results.box(slot.side)) for slot in slots(results, mission)]
    drawn = [(slot, scores) for slot, scores in drawn if scores]
    if drawn:
        boxes = axes.boxplot([list(scores) for _, scores in drawn],
                             positions=[slot.position for slot, _ in drawn], widths=0.8,
                             patch_artist=True, medianprops={'color': 'black'})
        for patch, (slot, _) in zip(boxes['boxes'], drawn, strict=True):
            patch.set_facecolor(slot.color)
    median = results.dummy_median(mission)
    if median is not None:
        axes.axhline(median, linestyle=':', color='black', linewidth=1.5, gid=DUMMY_LINE_ID,
                     label='dummy (median, simulation)')
    positions, labels = _ticks(results)
    axes.set_xticks(positions, labels)
    axes.set_title(mission.upper())
    axes.set_ylabel(SCORE_LABELS.get(mission, 'score'))
    axes.grid(axis='y', alpha=0.3)
    handles = _legend(results.plan.study) + axes.get_legend_handles_labels()[0]
    axes.legend(handles=handles, fontsize='small', loc='best')


def study_figure(results: StudyResults) -> Figure:
    """Return the figure of a study: one box-plot panel per mission, dummy median dotted."""
    plan = results.plan
    width = {1: 4.5, 2: 1.4 * len(plan.budgets) + 2.5, 3: 6.0}[plan.study]
    figure = Figure(figsize=(width * len(plan.missions), 4.2), dpi=120)
    panels = figure.subplots(1, len(plan.missions), squeeze=False)[0]
    for axes, mission in zip(panels, plan.missions, strict=True):
        _draw_panel(axes, results, mission)
    recorded, planned = results.designs
    partial = f', {recorded} of {planned} designs' if results.incomplete else ''
    figure.suptitle(f'Study {plan.study} (paper Fig. {FIGURE_NUMBERS[plan.study]}), '
                    f'{plan.scale.value} scale{partial}')
    figure.tight_layout()
    return figure


def save_figure(figure: Figure, folder: Path, stem: str) -> tuple[Path, Path]:
    """Write `figure` as <stem>.png and <stem>.svg in `folder`; return both paths."""
    png, svg = folder / f'{stem}.png', folder / f'{stem}.svg'
    with matplotlib.rc_context({'svg.hashsalt': stem}):  # the same SVG for the same data
        figure.savefig(png)
        figure.savefig(svg, metadata={'Date': None})
    return png, svg
