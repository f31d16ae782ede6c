"""Robot models: the constants of the simulated e-puck a mission file may swap.

RM1.1 (docs/reference-model.md) is the model every design is made with. A mission may name another
model with a top-level `robot_model:` entry, a shipped model name (`rm1.1`,
`pseudo-reality`, files in `maple_sim/robot_models/`) or the path of a robot-model file, so
that assessing control software on a different robot needs no code. A model changes the
sensor and wheel noise levels, the proximity and light response, the wheel gains and the
angle of the proximity ring; everything else (geometry, physics, range-and-bearing) is RM1.1.
The simulator applies a model only where it differs from RM1.1, so RM1.1 results stay bit for
bit what they were.
"""

from __future__ import annotations

from dataclasses import dataclass
import importlib.resources
import math
import os
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from maple_controller.user_input import InputError, read_text_file
from maple_sim.arena.mission_yaml import Field, parse_yaml
from maple_sim.sensors.noise import SENSOR_NOISE_LEVEL, WHEEL_NOISE_STD_DEV

FloatArray = NDArray[np.float64]
_KEYS = ('sensor_noise', 'wheel_noise_std_dev', 'wheel_gains', 'proximity_gain', 'light_gain',
         'proximity_angle_error_deg')


@dataclass(frozen=True)
class RobotModel:
    """The swappable constants of the simulated robot.

    Attributes:
        name: the model's name (its file name without `.yaml`).
        sensor_noise: half-width of the uniform noise on proximity, light and ground.
        wheel_noise_std_dev: standard deviation of the relative wheel-speed noise.
        wheel_gains: (left, right) factors from commanded to actual wheel speed.
        proximity_gain: factor on the noise-free proximity readings.
        light_gain: factor on the noise-free light readings.
        proximity_angle_error_deg: rotation of the proximity ring, degrees (counter-clockwise).
    """

    name: str = 'rm1.1'
    sensor_noise: float = SENSOR_NOISE_LEVEL
    wheel_noise_std_dev: float = WHEEL_NOISE_STD_DEV
    wheel_gains: tuple[float, float] = (1.0, 1.0)
    proximity_gain: float = 1.0
    light_gain: float = 1.0
    proximity_angle_error_deg: float = 0.0

    @property
    def is_reference(self) -> bool:
        """Whether every constant is RM1.1's (the name does not count)."""
        return _constants(self) == _constants(REFERENCE_MODEL)

    @property
    def proximity_angle_error_rad(self) -> float:
        """The rotation of the proximity ring, radians."""
        return math.radians(self.proximity_angle_error_deg)


def _constants(model: RobotModel) -> tuple[object, ...]:
    return tuple(getattr(model, key) for key in _KEYS)


REFERENCE_MODEL = RobotModel()
"""RM1.1, the default of every mission."""


def shipped_robot_models() -> tuple[str, ...]:
    """Return the names of the models shipped in `maple_sim/robot_models/`, sorted."""
    folder = importlib.resources.files('maple_sim') / 'robot_models'
    return tuple(sorted(entry.name[:-len('.yaml')] for entry in folder.iterdir()
                        if entry.name.endswith('.yaml')))


def read_robot_model(field: Field) -> RobotModel:
    """Return the model a mission's `robot_model` entry names (shipped name or file path).

    A relative path is taken from the mission file's folder.

    Raises:
        MissionError: naming the mission file, the field and what was expected.
    """
    text = field.string()
    if text in shipped_robot_models():
        resource = importlib.resources.files('maple_sim') / 'robot_models' / f'{text}.yaml'
        source = f'maple_sim/robot_models/{text}.yaml'
        return parse_robot_model(parse_yaml(resource.read_text(encoding='utf-8'), source),
                                 source, text)
    if not text.endswith(('.yaml', '.yml')):
        raise field.error(f'expected a shipped robot model {list(shipped_robot_models())} or '
                          f'the path of a .yaml robot-model file, got {text!r}')
    path = Path(text) if os.path.isabs(text) else Path(field.source).parent / text
    try:
        content = read_text_file(path)
    except InputError as error:
        raise field.error(f'cannot read the robot-model file: {error}') from None
    return parse_robot_model(parse_yaml(content, str(path)), str(path), path.stem)


def parse_robot_model(document: object, source: str, name: str) -> RobotModel:
    """Build a RobotModel from a parsed robot-model document, checking every field.

    Raises:
        MissionError: naming `source`, the field and what was expected.
    """
    entries = Field(document, '', source).mapping(_KEYS, ('description',))
    left, right = entries['wheel_gains'].numbers(2)
    if left <= 0.0 or right <= 0.0:
        raise entries['wheel_gains'].error(f'expected gains > 0, got [{left:g}, {right:g}]')
    angle = entries['proximity_angle_error_deg'].number()
    if abs(angle) > 45.0:
        raise entries['proximity_angle_error_deg'].error(
            f'expected an error within [-45, 45] degrees, got {angle:g}')
    return RobotModel(
        name=name, sensor_noise=entries['sensor_noise'].number(0.0),
        wheel_noise_std_dev=entries['wheel_noise_std_dev'].number(0.0),
        wheel_gains=(left, right), proximity_gain=entries['proximity_gain'].number(0.0),
        light_gain=entries['light_gain'].number(0.0), proximity_angle_error_deg=angle)


def noise_scales(models: tuple[RobotModel, ...]) -> FloatArray | None:
    """Return (B, 1, 1) sensor-noise factors relative to RM1.1, or None if all are RM1.1's."""
    if all(model.sensor_noise == SENSOR_NOISE_LEVEL for model in models):
        return None
    return np.array([model.sensor_noise / SENSOR_NOISE_LEVEL for model in models])[:, None, None]


@dataclass(frozen=True, eq=False)
class WheelResponse:
    """How B episodes' robots turn RM1.1 wheel-noise factors into their own.

    Attributes:
        noise_ratio: (B, 1, 1) float64 model wheel-noise std dev over RM1.1's.
        gains: (B, 1, 2) float64 (left, right) wheel gains.
    """

    noise_ratio: FloatArray
    gains: FloatArray

    @classmethod
    def of(cls, models: tuple[RobotModel, ...]) -> WheelResponse | None:
        """Return the response of B episodes' models, or None if all are RM1.1's wheels."""
        if all(model.wheel_noise_std_dev == WHEEL_NOISE_STD_DEV
               and model.wheel_gains == (1.0, 1.0) for model in models):
            return None
        ratio = np.array([model.wheel_noise_std_dev / WHEEL_NOISE_STD_DEV for model in models])
        gains = np.array([model.wheel_gains for model in models], dtype=np.float64)
        return cls(noise_ratio=ratio[:, None, None], gains=gains[:, None, :])

    def factors(self, reference_factors: FloatArray) -> FloatArray:
        """Return (B, N, 2) gain * (1 + N(0, std dev)) from RM1.1's (B, N, 2) 1 + N(0, 0.05)."""
        return self.gains * (1.0 + self.noise_ratio * (reference_factors - 1.0))
