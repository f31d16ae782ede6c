"""An arena's walls as the sensors see them: the inner faces rays and lines of sight meet."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from maple_sim.arena.geometry import Arena

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class WallGeometry:
    """An arena's walls as the sensor kernels cast rays at them, computed once per arena.

    Attributes:
        faces: (M, 6) float64 [start x, start y, edge x, edge y, normal x, normal y] of the
            walls' inner faces, metres (edge = end - start; the normal is the outward unit
            normal, so a centre p is apothem_m - p . normal from the face's line).
        apothem_m: distance from the arena centre to every inner face, metres.
    """

    faces: FloatArray
    apothem_m: float

    @classmethod
    def of(cls, arena: Arena) -> WallGeometry:
        """Return the wall geometry of `arena`."""
        polygon = arena.inner_boundary
        angles = polygon.normal_angles_rad()
        segments = arena.wall_segments_m()
        faces = np.column_stack([segments[:, 0], segments[:, 1] - segments[:, 0],
                                 np.cos(angles), np.sin(angles)])
        return cls(faces=faces, apothem_m=polygon.apothem_m)
