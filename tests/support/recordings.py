"""Recordings of synthetic contract steps, written as the batch path records an episode."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from maple_design.recording.episode_recording import EpisodeRecorder
from maple_design.ros.contract_loopback import ContractStep, synthetic_contract_step


def record_steps(path: Path, num_robots: int, steps: list[ContractStep],
                 metadata: Mapping[str, str] | None = None) -> Path:
    """Record every topic of `steps` (sensing, commands, tracking) to `path`."""
    recorder = EpisodeRecorder(path, num_robots, steps[0].markers, metadata)
    for values in steps:
        recorder.record_sensing(values.step, values.readings, 0)
        recorder.record_commands(values.step, values.command, 0)
        recorder.record_tracking(values.step, values.poses, 0, values.score)
    recorder.close()
    return path


def synthetic_steps(seed: int, num_robots: int, count: int) -> list[ContractStep]:
    """`count` consecutive synthetic contract steps of `num_robots` robots."""
    return [synthetic_contract_step(seed=seed, num_robots=num_robots, step=t)
            for t in range(count)]
