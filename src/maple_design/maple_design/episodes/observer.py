"""The hook through which an episode's steps can be watched (recording, rendering) from outside.

The batch runner calls an observer after every stage of every step; it never needs to know
whether the observer writes MCAP (a ROS adapter) or draws a picture.
"""

from __future__ import annotations

from typing import Protocol

from maple_controller.reference_model import SensorReadings, WheelCommand
from maple_sim.poses import RobotPoses


class StepObserver(Protocol):
    """Receives one batch's values as they are computed (episode axis B first)."""

    def on_sensing(self, step: int, readings: SensorReadings) -> None:
        """The readings of step `step`."""
        ...

    def on_commands(self, step: int, command: WheelCommand) -> None:
        """The wheel commands answering the readings of `step`."""
        ...

    def on_tracking(self, step: int, poses: RobotPoses, scores: list[float]) -> None:
        """The poses at `step` and every episode's score so far."""
        ...

    def close(self, completed: bool) -> None:
        """The batch is over (`completed` False when it stopped on an error)."""
        ...
