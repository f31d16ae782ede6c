"""The progress plot of a design run: the best so far against the budget used."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from matplotlib.figure import Figure


def plot_progress(path: Path, used: Sequence[int], best: Sequence[float], title: str) -> Path:
    """Write a PNG of `best` (mean training score of the best so far) against `used` runs.

    A `Figure` of its own, not pyplot's shared state: several design runs of a study plot at
    once, each in its thread.
    """
    figure = Figure(figsize=(6, 3.5), dpi=120)
    axes = figure.subplots()
    axes.step(list(used), list(best), where='post', marker='o', markersize=3)
    axes.set_xlabel('simulation runs used')
    axes.set_ylabel('best so far (mean training score)')
    axes.set_title(title)
    axes.grid(alpha=0.3)
    figure.tight_layout()
    figure.savefig(path)
    return path
