"""B episode spaces stepped together: one compiled call drives, steps and reads them all.

Each episode keeps its own pymunk Space (so its result never depends on its batch); only the
bookkeeping around the stepping is shared, so it costs a few numpy calls per step instead of
a few per episode.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from maple_sim.physics.space import BodyRecords, EpisodeSpace


class SpaceBatch:
    """The spaces of B episodes of N robots each, read and written as one.

    Args:
        episodes: (B,) the episode spaces, all with N robots.

    Raises:
        ValueError: on no episodes or episodes of different robot counts.
    """

    def __init__(self, episodes: Sequence[EpisodeSpace]) -> None:
        self.episodes = tuple(episodes)
        counts = sorted({episode.num_robots for episode in self.episodes})
        if len(counts) != 1:
            raise ValueError(f'expected episodes of one robot count, got counts {counts}')
        substeps = sorted({episode.substeps for episode in self.episodes})
        if len(substeps) != 1:
            raise ValueError(f'expected episodes of one sub-step count, got {substeps}')
        self._substeps = substeps[0]
        self._records = BodyRecords(tuple(episode.space for episode in self.episodes),
                                    tuple(episode.robots for episode in self.episodes))
        self._records.read()

    def pose_arrays(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return (B, N, 2) float64 centres in metres and (B, N) float64 yaws in [-pi, pi).

        Both are read-only and belong to this batch until the next `drive`.
        """
        return self._records.position_m, self._records.yaw_rad

    def drive(self, linear_m_s: NDArray[np.float64], angular_rad_s: NDArray[np.float64]
              ) -> None:
        """Advance every episode one control step with its control bodies' velocities.

        Episode b does exactly what `episodes[b].drive(linear_m_s[b], angular_rad_s[b])` does.

        Args:
            linear_m_s: (B, N, 2) float64 arena-frame velocities of the control bodies, m/s.
            angular_rad_s: (B, N) float64 angular velocities of the control bodies, rad/s.
        """
        self._records.drive(linear_m_s, angular_rad_s, self._substeps)
