"""A real e-puck's sensor calibration: raw driver values to RM1.1 readings, and back.

Each reading is normalised as ARGoS's real e-puck does it: clamp the value to [low, high],
then (value - low) / (high - low), with per-robot, per-sensor bounds:

- proximity: low = the mean intensity with nothing near, high = the largest seen near an
  obstacle;
- light: the value is 4096 - raw (the raw value falls as light rises), low = its mean with
  the lamp off (`base`), high = 4096;
- ground: low = the mean raw value over black floor, high = over white floor.

A robot without a calibration file runs on `DEFAULT_CALIBRATION` (documented bounds of an
uncalibrated e-puck2). The file is YAML (docs/real-robots.md shows one); a file that cannot
be read or breaks the layout is one `CalibrationError` naming the file and the field.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
import math
from pathlib import Path

import yaml

from maple_controller.epuck2_driver import NUM_GROUND, NUM_LIGHT, NUM_PROXIMITY
from maple_controller.user_input import InputError, load_yaml, read_text_file

LIGHT_FULL_SCALE = 4096.0
"""The light value is 4096 - raw, and its upper bound is 4096 (raw 0: the brightest)."""


class CalibrationError(ValueError):
    """A calibration file that cannot be used: names the file and the field at fault."""


@dataclass(frozen=True)
class Calibration:
    """The normalisation bounds of one robot's sensors.

    Attributes:
        robot: the robot's name ('epuck_01'), or '' for the defaults.
        proximity_min: 8 intensities with nothing near (ps0 .. ps7).
        proximity_max: 8 intensities near an obstacle, each above its minimum.
        light_base: 8 values of 4096 - raw with the lamp off, each below 4096.
        ground_black: 3 raw ground values over black floor.
        ground_white: 3 raw ground values over white floor, each above black's.
    """

    robot: str
    proximity_min: tuple[float, ...]
    proximity_max: tuple[float, ...]
    light_base: tuple[float, ...]
    ground_black: tuple[float, ...]
    ground_white: tuple[float, ...]

    def __post_init__(self) -> None:
        """Check the counts and that every high bound exceeds its low bound."""
        counts = {'proximity_min': NUM_PROXIMITY, 'proximity_max': NUM_PROXIMITY,
                  'light_base': NUM_LIGHT, 'ground_black': NUM_GROUND,
                  'ground_white': NUM_GROUND}
        for field, count in counts.items():
            values = getattr(self, field)
            if len(values) != count or not all(math.isfinite(v) for v in values):
                raise CalibrationError(f'{field}: expected {count} finite numbers, got '
                                       f'{list(values)}')
        for field, lows, highs in (
                ('proximity', self.proximity_min, self.proximity_max),
                ('light', self.light_base, (LIGHT_FULL_SCALE,) * NUM_LIGHT),
                ('ground', self.ground_black, self.ground_white)):
            bad = [i for i, (low, high) in enumerate(zip(lows, highs, strict=True))
                   if not low < high]
            if bad:
                raise CalibrationError(f'{field}: sensor {bad[0]} has its low bound '
                                       f'{lows[bad[0]]} not below its high bound '
                                       f'{highs[bad[0]]}')


DEFAULT_CALIBRATION = Calibration(
    robot='', proximity_min=(100.0,) * NUM_PROXIMITY, proximity_max=(3000.0,) * NUM_PROXIMITY,
    light_base=(200.0,) * NUM_LIGHT, ground_black=(300.0,) * NUM_GROUND,
    ground_white=(1000.0,) * NUM_GROUND)
"""An uncalibrated e-puck2: proximity over [100, 3000], light base 200, ground [300, 1000]."""


def normalise(value: float, low: float, high: float) -> float:
    """Return `value` clamped to [low, high] and mapped to [0, 1]."""
    return (min(max(value, low), high) - low) / (high - low)


def proximity_readings(calibration: Calibration, intensities: Sequence[float]) -> list[float]:
    """Return the 8 RM1.1 proximity readings of ps0 .. ps7's intensities."""
    return [normalise(v, low, high) for v, low, high in
            zip(intensities, calibration.proximity_min, calibration.proximity_max, strict=True)]


def light_readings(calibration: Calibration, raws: Sequence[float]) -> list[float]:
    """Return the 8 RM1.1 light readings of ls0 .. ls7's raw values."""
    return [normalise(LIGHT_FULL_SCALE - raw, base, LIGHT_FULL_SCALE)
            for raw, base in zip(raws, calibration.light_base, strict=True)]


def ground_readings(calibration: Calibration, raws: Sequence[float]) -> list[float]:
    """Return the 3 RM1.1 ground readings of gs0 .. gs2's raw values."""
    return [normalise(raw, black, white) for raw, black, white in
            zip(raws, calibration.ground_black, calibration.ground_white, strict=True)]


# --- calibration phases ----------------------------------------------------------------------

@dataclass(frozen=True)
class PhaseSamples:
    """The raw values recorded in each calibration phase, one list of samples per phase.

    Each sample is one driver message set: 8 intensities, 8 light raws or 3 ground raws.

    Attributes:
        nothing_near: proximity intensities with no obstacle within reach.
        obstacle_around: proximity intensities while an obstacle goes round the robot.
        lamp_off: light raws in the dark.
        black_floor: ground raws over black floor.
        white_floor: ground raws over white floor.
    """

    nothing_near: Sequence[Sequence[float]]
    obstacle_around: Sequence[Sequence[float]]
    lamp_off: Sequence[Sequence[float]]
    black_floor: Sequence[Sequence[float]]
    white_floor: Sequence[Sequence[float]]


def _means(samples: Sequence[Sequence[float]], phase: str) -> tuple[float, ...]:
    if not samples:
        raise CalibrationError(f'phase {phase} recorded no sample')
    return tuple(sum(column) / len(column) for column in zip(*samples, strict=True))


def calibration_from_phases(robot: str, samples: PhaseSamples) -> Calibration:
    """Return the calibration the recorded phases give (means, and the proximity maxima).

    Raises:
        CalibrationError: on a phase without samples, or bounds that do not order (an
            obstacle never seen, a lamp that was on, floors swapped), naming the sensor.
    """
    if not samples.obstacle_around:
        raise CalibrationError('phase obstacle_around recorded no sample')
    return Calibration(
        robot=robot,
        proximity_min=_means(samples.nothing_near, 'nothing_near'),
        proximity_max=tuple(max(column) for column in zip(*samples.obstacle_around,
                                                           strict=True)),
        light_base=tuple(LIGHT_FULL_SCALE - m for m in _means(samples.lamp_off, 'lamp_off')),
        ground_black=_means(samples.black_floor, 'black_floor'),
        ground_white=_means(samples.white_floor, 'white_floor'))


# --- the file --------------------------------------------------------------------------------

_LAYOUT = (('proximity', ('min', 'max')), ('light', ('base',)), ('ground', ('black', 'white')))
_SECTIONS = tuple(section for section, _ in _LAYOUT)


def calibration_to_document(calibration: Calibration) -> dict[str, object]:
    """Return the YAML document of a calibration (plain dicts and lists)."""
    return {'robot': calibration.robot,
            'proximity': {'min': list(calibration.proximity_min),
                          'max': list(calibration.proximity_max)},
            'light': {'base': list(calibration.light_base)},
            'ground': {'black': list(calibration.ground_black),
                       'white': list(calibration.ground_white)}}


def _numbers(document: Mapping, section: str, key: str, source: str) -> tuple[float, ...]:
    values = document[section].get(key) if isinstance(document[section], Mapping) else None
    if not isinstance(values, list) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        raise CalibrationError(f'{source}: field {section}.{key}: expected a list of numbers, '
                               f'got {values!r}')
    return tuple(float(v) for v in values)


def document_to_calibration(document: object, source: str) -> Calibration:
    """Return the calibration of a YAML document read from `source`.

    Raises:
        CalibrationError: naming `source` and the field that is missing or wrong.
    """
    if not isinstance(document, Mapping):
        raise CalibrationError(f'{source}: expected a mapping with robot, proximity, light '
                               'and ground')
    unknown = set(document) - {'robot', *_SECTIONS}
    missing = [s for s in _SECTIONS if s not in document]
    if unknown or missing:
        field = sorted(map(str, unknown))[0] if unknown else missing[0]
        raise CalibrationError(f'{source}: field {field}: '
                               + ('unknown' if unknown else 'missing'))
    robot = document.get('robot', '')
    if not isinstance(robot, str):
        raise CalibrationError(f'{source}: field robot: expected a name, got {robot!r}')
    values = {f'{section}_{key}': _numbers(document, section, key, source)
              for section, keys in _LAYOUT for key in keys}
    try:
        return Calibration(robot=robot, proximity_min=values['proximity_min'],
                           proximity_max=values['proximity_max'],
                           light_base=values['light_base'],
                           ground_black=values['ground_black'],
                           ground_white=values['ground_white'])
    except CalibrationError as error:
        raise CalibrationError(f'{source}: {error}') from None


def calibration_path(folder: str | Path, robot: str) -> Path:
    """The file of robot `robot`'s calibration in `folder`: '<folder>/<robot>.yaml'."""
    return Path(folder) / f'{robot}.yaml'


def calibration_to_text(calibration: Calibration) -> str:
    """Return the YAML text of a calibration, which `load_calibration` reads back equal."""
    return yaml.safe_dump(calibration_to_document(calibration), sort_keys=False)


def load_calibration(path: str | Path | None) -> Calibration:
    """Return the calibration in the file `path`, or the defaults when `path` is empty.

    Raises:
        CalibrationError: one line naming the file (missing, unreadable, not YAML) or the
            field at fault.
    """
    if not path:
        return DEFAULT_CALIBRATION
    try:
        document = load_yaml(read_text_file(path), str(path))
    except InputError as error:
        raise CalibrationError(str(error)) from None
    return document_to_calibration(document, str(path))
