"""The guided calibration of one e-puck2, without ROS: phases, instructions and the result.

A calibration walks the operator through the phases the bounds come from (see
`calibration`): nothing near the robot, an obstacle taken slowly round it, the lamp off,
the lamp on, then the robot on black and on white floor (robots with a ground module only).
Each phase tells the operator what to set up, waits until they are ready, then records the
driver's raw values of one sensor group for a while. The lamp-on phase sets no bound (the
light's upper bound is the sensor's full scale); it checks that the lamp is seen at all, so
that a lamp left on in the dark phase is caught there and then.

The operator (who reads and confirms) and the recorder (which samples the driver) are
passed in, so the same flow runs at a terminal against a robot, and in a test from a script.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

from maple_controller import calibration as cal
from maple_controller.calibration import Calibration, CalibrationError, PhaseSamples

PROXIMITY, LIGHT, GROUND = 'ps', 'ls', 'gs'
"""The driver's sensor groups a phase records (the prefixes of its topics)."""


@dataclass(frozen=True)
class Phase:
    """One step of the calibration.

    Attributes:
        name: the phase's name, as `PhaseSamples` names it (and 'lamp_on').
        sensors: the sensor group recorded: PROXIMITY, LIGHT or GROUND.
        instruction: what the operator sets up before recording starts.
        duration_s: how long the driver is recorded.
    """

    name: str
    sensors: str
    instruction: str
    duration_s: float


class Operator(Protocol):
    """The person calibrating: reads a line, and says when the set-up is ready."""

    def tell(self, text: str) -> None:
        """Show one line of guidance."""

    def wait_until_ready(self, instruction: str) -> None:
        """Show the phase's instruction; return once the operator has set it up."""


class Recorder(Protocol):
    """The robot's driver, sampled."""

    def record(self, sensors: str, duration_s: float) -> list[list[float]]:
        """Return the raw values of group `sensors`, one list per sample, over `duration_s`."""


def calibration_phases(robot: str, ground_module: bool, still_s: float = 3.0,
                       obstacle_s: float = 20.0) -> tuple[Phase, ...]:
    """Return the phases of robot `robot`'s calibration, in the order they run.

    Args:
        robot: the robot's name, for the instructions.
        ground_module: the robot carries the ground module (else no floor phases).
        still_s: how long each still phase records.
        obstacle_s: how long the obstacle phase records (time to go round the robot).
    """
    phases = [
        Phase('nothing_near', PROXIMITY,
              f'Put {robot} on the floor with nothing within 20 cm of it.', still_s),
        Phase('obstacle_around', PROXIMITY,
              f'Take an obstacle slowly round {robot}, almost touching each of its 8 '
              f'sensors, for {obstacle_s:g} s once recording starts.', obstacle_s),
        Phase('lamp_off', LIGHT, 'Turn the lamp off (the room as dark as in a trial).',
              still_s),
        Phase('lamp_on', LIGHT, f'Turn the lamp on, as in a trial, in sight of {robot}.',
              still_s),
    ]
    if ground_module:
        phases += [
            Phase('black_floor', GROUND, f'Put {robot} on black floor.', still_s),
            Phase('white_floor', GROUND, f'Put {robot} on white floor.', still_s),
        ]
    return tuple(phases)


def record_phases(phases: Sequence[Phase], operator: Operator, recorder: Recorder
                  ) -> dict[str, list[list[float]]]:
    """Run every phase: instruct, wait for the operator, record. Return samples by phase."""
    samples: dict[str, list[list[float]]] = {}
    for number, phase in enumerate(phases, start=1):
        operator.wait_until_ready(f'[{number}/{len(phases)}] {phase.instruction}')
        operator.tell(f'recording {phase.name} for {phase.duration_s:g} s ...')
        samples[phase.name] = recorder.record(phase.sensors, phase.duration_s)
        operator.tell(f'{phase.name}: {len(samples[phase.name])} samples')
    return samples


def check_lamp_seen(calibration: Calibration, lamp_on: Sequence[Sequence[float]]) -> None:
    """Raise unless some light sensor saw the lamp brighter than the dark base.

    Raises:
        CalibrationError: naming the lamp_on phase, when no sample of any sensor rose above
            its base (the lamp was off, or already on in the dark phase).
    """
    if not lamp_on:
        raise CalibrationError('phase lamp_on recorded no sample')
    brightest = max(max(cal.light_readings(calibration, sample)) for sample in lamp_on)
    if brightest <= 0.0:
        raise CalibrationError('phase lamp_on: no light sensor read the lamp brighter than '
                               'with the lamp off; was the lamp off then, and on now?')


def calibration_of_samples(robot: str, samples: dict[str, list[list[float]]]) -> Calibration:
    """Return the calibration the recorded phases give.

    A robot recorded without floor phases (no ground module) keeps the default ground
    bounds, which its bridge never uses.

    Raises:
        CalibrationError: as `calibration.calibration_from_phases`, or `check_lamp_seen`.
    """
    ground_default = cal.DEFAULT_CALIBRATION
    floors = {
        'black_floor': samples.get('black_floor', [list(ground_default.ground_black)]),
        'white_floor': samples.get('white_floor', [list(ground_default.ground_white)])}
    calibration = cal.calibration_from_phases(robot, PhaseSamples(
        nothing_near=samples.get('nothing_near', []),
        obstacle_around=samples.get('obstacle_around', []),
        lamp_off=samples.get('lamp_off', []), **floors))
    check_lamp_seen(calibration, samples.get('lamp_on', []))
    return calibration


def calibrate(robot: str, phases: Sequence[Phase], operator: Operator, recorder: Recorder
              ) -> Calibration:
    """Guide the operator through `phases` and return robot `robot`'s calibration.

    Raises:
        CalibrationError: when what was recorded gives no usable bounds (naming the phase
            or the sensor).
    """
    return calibration_of_samples(robot, record_phases(phases, operator, recorder))
