"""Chipmunk's own settings of an episode's Space: solver iterations, collision slop, index.

What the simulator used before these settings existed, and so the defaults here, is what a
fresh `pymunk.Space()` has (pymunk 7.4.0, checked by `tests/maple_sim/test_chipmunk.py`):
10 solver iterations, a collision slop of 0.1 m as Chipmunk stores it (the single-precision
literal `0.1f`, so 0.10000000149011612 as a double), and the axis-aligned bounding-box tree as
the spatial index of both static and moving shapes.

What the reference sets (ARGoS3, `ilpincy/argos3` at commit 421bd76, 2025-03-10), read from
`src/plugins/simulator/physics_engines/dynamics2d/dynamics2d_engine.cpp` and the Chipmunk it
bundles (`dynamics2d/chipmunk-physics`, Chipmunk 6.0.2):

- Solver iterations: the engine sets the Space's `iterations` to its own `iterations`
  attribute, the physics steps per 0.1 s control step (`physics_engine.cpp`: 10 unless the
  experiment file says otherwise). The one number is both the sub-step count and the solver
  iteration count there; at its default 10, the solver iterations equal Chipmunk's default
  10, which is ours. (At our design runs' 2 sub-steps we keep 10 solver iterations; ARGoS's
  coupling would give 2.)
- Spatial index: Chipmunk's default bounding-box tree; a spatial hash only when the
  experiment file has a `<spatial_hash>` element under `<dynamics2d>` (cell size and cell
  count, both mandatory), which the AutoMoDe missions do not have.
- Collision slop: not set, so Chipmunk 6.0.2's `cpSpaceInit` default, `0.1f`, as ours; the
  collision bias (0.9 to the power 60) and contact persistence (3) are the same defaults too.

So the reference's settings are today's, and `REFERENCE_CHIPMUNK` is both.
`experiments/chipmunk_study.py` measures which other settings the scores cannot tell apart.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import numbers

import pymunk

REFERENCE_ITERATIONS = 10
"""Chipmunk's solver iterations per step: its default and the reference's (see above)."""

PYMUNK_COLLISION_SLOP_M = 0.10000000149011612
"""Chipmunk's default collision slop, `0.1f` widened to a double: the value a fresh Space has,
so setting it changes no bit."""

DEFAULT_HASH_COUNT = 1000
"""Cells of a spatial hash unless told otherwise: Chipmunk's advice is about ten times the
shapes in the Space (20 e-pucks and a few walls here)."""

MAX_ITERATIONS = 1000
MAX_HASH_COUNT = 10_000_000


@dataclass(frozen=True)
class ChipmunkSettings:
    """How an episode's pymunk Space is configured beyond its bodies.

    A small hashable value: episodes of different settings never share a batch, and a spec
    carrying it can be shipped to another process.

    Attributes:
        iterations: solver iterations per physics step, 1 .. 1000 (10: the reference's).
        collision_slop_m: overlap in metres the solver leaves uncorrected, finite and >= 0
            (Chipmunk's default by default).
        spatial_hash_cell_m: None for Chipmunk's bounding-box tree (the reference's), or the
            cell size in metres of a spatial hash, finite and > 0.
        spatial_hash_count: the hash's suggested minimum number of cells, 1 .. 10**7; used only
            with a cell size.

    Raises:
        ValueError: on a value out of range or of the wrong type, naming the field.
    """

    iterations: int = REFERENCE_ITERATIONS
    collision_slop_m: float = PYMUNK_COLLISION_SLOP_M
    spatial_hash_cell_m: float | None = None
    spatial_hash_count: int = DEFAULT_HASH_COUNT

    def __post_init__(self) -> None:
        # numpy scalars are taken and stored as Python numbers, so equal settings hash alike
        object.__setattr__(self, 'iterations',
                           _integer('iterations', self.iterations, 1, MAX_ITERATIONS))
        object.__setattr__(self, 'spatial_hash_count', _integer(
            'spatial_hash_count', self.spatial_hash_count, 1, MAX_HASH_COUNT))
        object.__setattr__(self, 'collision_slop_m',
                           _metres('collision_slop_m', self.collision_slop_m, positive=False))
        if self.spatial_hash_cell_m is not None:
            object.__setattr__(self, 'spatial_hash_cell_m', _metres(
                'spatial_hash_cell_m', self.spatial_hash_cell_m, positive=True))

    def configure(self, space: pymunk.Space) -> None:
        """Apply the settings to a Space, before shapes are added to it.

        The default settings write the values a fresh Space already has, so they change no
        bit of any result.
        """
        space.iterations = self.iterations
        space.collision_slop = self.collision_slop_m
        if self.spatial_hash_cell_m is not None:
            space.use_spatial_hash(self.spatial_hash_cell_m, self.spatial_hash_count)

    def label(self) -> str:
        """Return a short description for tables, e.g. 'iterations 10, tree, slop 0.1 m'."""
        index = ('tree' if self.spatial_hash_cell_m is None else
                 f'hash {self.spatial_hash_cell_m:g} m x {self.spatial_hash_count}')
        return f'iterations {self.iterations}, {index}, slop {self.collision_slop_m:.3g} m'


def _integer(field: str, value: object, low: int, high: int) -> int:
    """Return `value` as an int, or raise a ValueError naming the field."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or \
            not low <= value <= high:
        raise ValueError(f'ChipmunkSettings.{field} must be an integer in [{low}, {high}], '
                         f'got {value!r}')
    return int(value)


def _metres(field: str, value: object, positive: bool) -> float:
    """Return `value` as a float, or raise a ValueError naming the field."""
    bound = '> 0' if positive else '>= 0'
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or \
            not math.isfinite(value) or value < 0 or (positive and value == 0):
        raise ValueError(f'ChipmunkSettings.{field} must be a finite number {bound} (metres), '
                         f'got {value!r}')
    return float(value)


REFERENCE_CHIPMUNK = ChipmunkSettings()
"""The reference's settings, which are also Chipmunk's and pymunk's defaults."""
