"""The fast path: B episodes of N robots stepped together, in one process.

Simulation and scoring work on (B, N) arrays; the control software runs in compiled kernels
(`execution.controller.make_design_controller`, equal bit for bit to the robot's numpy
controller, which the graph path runs). Each step: the robots sense, their control software
answers with wheel commands, the physics moves them, and the overhead camera scores the new
poses (steps 1..T, as the tracker does), so a batch episode and a graph episode give the
same score.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from maple_controller.software.automode_string import parse_software
from maple_design.episodes.missions import cached_mission
from maple_design.episodes.observer import StepObserver
from maple_design.episodes.spec import EpisodeResult, EpisodeSpec
from maple_design.execution.controller import make_design_controller
from maple_sim.arena.mission import Mission
from maple_sim.simulation import BatchSimulation
from maple_tracking.objectives import objective_for


class EpisodeError(ValueError):
    """Episodes that cannot share a batch (profile, duration or physics differ), or bad input."""


def _check_batch(specs: Sequence[EpisodeSpec], missions: Sequence[Mission]) -> None:
    if not specs:
        raise EpisodeError('no episode to run')
    if len({spec.profile for spec in specs}) != 1:
        raise EpisodeError('the episodes of one batch must share a module profile')
    if len({spec.substeps for spec in specs}) != 1:
        raise EpisodeError('the episodes of one batch must share the physics sub-steps')
    if len({spec.chipmunk for spec in specs}) != 1:
        raise EpisodeError('the episodes of one batch must share the Chipmunk settings')
    if len({(m.duration_steps, m.num_robots) for m in missions}) != 1:
        raise EpisodeError('the missions of one batch must share duration and swarm size')


class _Scoring:
    """The objectives of a batch, one per mission, each over the episodes that play it."""

    def __init__(self, missions: Sequence[Mission]) -> None:
        names = [mission.source for mission in missions]
        self._groups = []
        for source in dict.fromkeys(names):
            episodes = np.array([b for b, name in enumerate(names) if name == source])
            objective = objective_for(missions[int(episodes[0])])
            state = objective.initial_state(len(episodes), missions[0].num_robots)
            self._groups.append([episodes, objective, state])
        self.scores = np.zeros(len(missions))

    def update(self, position_m: np.ndarray) -> None:
        for group in self._groups:
            episodes, objective, state = group
            group[2] = objective.update(state, position_m[episodes])
            self.scores[episodes] = group[2].score


def run_batch(specs: Sequence[EpisodeSpec],
              observer: StepObserver | None = None) -> list[EpisodeResult]:
    """Run the episodes of `specs` together and return their results, in order.

    Raises:
        EpisodeError: on episodes that cannot share a batch, or a sub-step count below 1.
        MissionError, SoftwareError, SeedError: on bad missions, software strings or seeds.
    """
    missions = [cached_mission(spec.mission) for spec in specs]
    _check_batch(specs, missions)
    seeds = [spec.seed for spec in specs]
    controller = make_design_controller([parse_software(spec.software) for spec in specs],
                                        specs[0].profile, num_robots=missions[0].num_robots)
    try:
        simulation = BatchSimulation(substeps=specs[0].substeps, chipmunk=specs[0].chipmunk)
    except ValueError as error:
        raise EpisodeError(str(error)) from None
    readings = simulation.reset(missions, seeds)
    controller.reset(seeds)
    scoring = _Scoring(missions)
    completed = False
    try:
        if observer is not None:
            observer.on_tracking(0, simulation.poses(), scoring.scores.tolist())
        for step in range(missions[0].duration_steps):
            readings = _play_step(step, readings, controller, simulation, scoring, observer)
        if observer is not None:
            observer.on_sensing(missions[0].duration_steps, readings)
        completed = True
    finally:
        if observer is not None:
            observer.close(completed)
    return [EpisodeResult(spec, float(score)) for spec, score in zip(specs, scoring.scores,
                                                                     strict=True)]


def _play_step(step: int, readings: object, controller: object, simulation: BatchSimulation,
               scoring: _Scoring, observer: StepObserver | None) -> object:
    command = controller.step(readings, step)
    if observer is not None:
        observer.on_sensing(step, readings)
        observer.on_commands(step, command)
    readings = simulation.step(command)
    poses = simulation.poses()
    scoring.update(poses.position_m)
    if observer is not None:
        observer.on_tracking(step + 1, poses, scoring.scores.tolist())
    return readings
