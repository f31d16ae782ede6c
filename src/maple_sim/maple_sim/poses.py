"""Where every robot is: the world's poses of a batch, the state the overhead camera tracks.

The simulator's physics and sensors produce and read them, the tracker scores them and the
recorder publishes them on /tracking/poses (`maple_controller.contract.payloads` gives the
message payload). They are the world's, not the robot's: no controller ever sees a pose.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from maple_controller.validation import (
    check_range,
    FloatArray,
    frozen_array,
    identical,
    ReadingsError,
)


@dataclass(frozen=True, eq=False)
class RobotPoses:
    """The overhead camera's view: every robot's pose in the arena frame.

    Attributes:
        position_m: (B, N, 2) float64, x and y of each robot's centre.
        yaw_rad: (B, N) float64 in [-pi, pi], heading counter-clockwise from the x axis.

    Raises:
        ReadingsError: on a shape mismatch, a non-finite position or a heading out of range.
    """

    position_m: FloatArray
    yaw_rad: FloatArray

    def __post_init__(self) -> None:
        """Validate and freeze both arrays."""
        shape = np.shape(self.position_m)
        if len(shape) != 3 or shape[2] != 2:
            raise ReadingsError(f'position_m: expected shape (B, N, 2), got {shape}')
        object.__setattr__(
            self, 'position_m', frozen_array('position_m', self.position_m, np.float64, shape))
        object.__setattr__(
            self, 'yaw_rad', frozen_array('yaw_rad', self.yaw_rad, np.float64, shape[:2]))
        if not np.isfinite(self.position_m).all():
            raise ReadingsError('position_m: every position must be finite')
        check_range('yaw_rad', self.yaw_rad, -math.pi, math.pi)

    def identical_to(self, other: RobotPoses) -> bool:
        """Return True when both hold the same values bit for bit."""
        return (identical(self.position_m, other.position_m)
                and identical(self.yaw_rad, other.yaw_rad))
