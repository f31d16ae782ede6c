"""The floor: its colours as data and the single floor-colour query of the suite.

The ground sensor and every objective ask `floor_colour_at`, so what a robot senses and what
the tracker scores can never disagree (the fix for the reference's duplicated
`GetFloorColor` / `PostStep` geometry: one floor query for everyone).
"""

from __future__ import annotations

from dataclasses import dataclass
import enum
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from maple_sim.arena.geometry import Region

if TYPE_CHECKING:
    from maple_sim.arena.mission import Mission

GRAYSCALE_LEVELS = 255.0
"""Full scale of the reference's 8-bit grayscale (a reading is level / 255)."""


@enum.unique
class FloorColour(enum.IntEnum):
    """The floor colours of RM1.1, valued by their 8-bit grayscale level.

    See docs/reference-model.md, "RM1.1".

    GRAY is ARGoS's GRAY50, (127, 127, 127), so the ground sensor reads 127/255 = 0.498.
    """

    BLACK = 0
    GRAY = 127
    WHITE = 255

    @property
    def grayscale(self) -> float:
        """The noise-free ground reading of this colour, in [0, 1]."""
        return self.value / GRAYSCALE_LEVELS


@dataclass(frozen=True)
class FloorRegion:
    """A patch of floor painted in one colour.

    Attributes:
        shape: where the patch is, arena frame.
        colour: its colour.
    """

    shape: Region
    colour: FloorColour


@dataclass(frozen=True)
class Floor:
    """The arena floor: a default colour with regions painted over it in order.

    Attributes:
        default_colour: colour where no region lies.
        regions: painted patches; a later region is drawn over an earlier one.
    """

    default_colour: FloorColour
    regions: tuple[FloorRegion, ...]

    def colour_at(self, points: ArrayLike) -> NDArray[np.uint8]:
        """Return the colour under each point (see `floor_colour_at`)."""
        array = np.asarray(points, dtype=np.float64)
        colours = np.full(array.shape[:-1], int(self.default_colour), dtype=np.uint8)
        for region in self.regions:
            colours[region.shape.contains(array)] = int(region.colour)
        return colours


def floor_colour_at(points: ArrayLike, mission: Mission) -> NDArray[np.uint8]:
    """Return the floor colour under each point of the mission's arena.

    Args:
        points: (..., 2) float64, arena-frame positions, metres.
        mission: the mission whose floor is asked.

    Returns:
        (...) uint8 `FloorColour` values (grayscale levels 0, 127 or 255).
    """
    return mission.floor.colour_at(points)


def floor_grayscale_at(points: ArrayLike, mission: Mission) -> NDArray[np.float64]:
    """Return the noise-free ground reading under each point (black 0, gray 0.498, white 1).

    Args:
        points: (..., 2) float64, arena-frame positions, metres.
        mission: the mission whose floor is asked.

    Returns:
        (...) float64 in [0, 1].
    """
    return floor_colour_at(points, mission) / GRAYSCALE_LEVELS
