"""Per-robot calibration: ARGoS's real e-puck normalisation, the phases and the YAML file."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st
import pytest

from maple_controller import calibration as cal
from maple_controller.calibration import CalibrationError, DEFAULT_CALIBRATION
from support import epuck2_driver_model as model

readings = st.floats(0.0, 1.0)


def test_normalisation_clamps_then_maps_to_the_unit_interval():
    assert cal.normalise(50, 100, 3000) == 0.0
    assert cal.normalise(5000, 100, 3000) == 1.0
    assert cal.normalise(1550, 100, 3000) == 0.5


def test_light_is_4096_minus_raw_over_base_to_4096():
    light = cal.light_readings(DEFAULT_CALIBRATION, [4096 - 200, 0, 4096 - 2148] + [4000] * 5)
    assert light[:3] == [0.0, 1.0, 0.5]


def test_ground_reads_black_as_0_and_white_as_1():
    assert cal.ground_readings(DEFAULT_CALIBRATION, [300, 1000, 650]) == [0.0, 1.0, 0.5]


@given(st.lists(readings, min_size=8, max_size=8), st.lists(readings, min_size=8, max_size=8),
       st.lists(readings, min_size=3, max_size=3))
def test_raw_values_of_readings_come_back_within_half_a_raw_unit(proximity, light, ground):
    c = DEFAULT_CALIBRATION
    back = cal.proximity_readings(c, model.proximity_intensities(c, proximity))
    assert max(abs(a - b) for a, b in zip(back, proximity, strict=True)) <= 0.5 / 2900 + 1e-15
    back = cal.light_readings(c, model.light_raws(c, light))
    assert max(abs(a - b) for a, b in zip(back, light, strict=True)) <= 0.5 / 3896 + 1e-15
    back = cal.ground_readings(c, model.ground_raws(c, ground))
    assert max(abs(a - b) for a, b in zip(back, ground, strict=True)) <= 0.5 / 700 + 1e-15


def samples(value, count=8, n=5):
    return [[value + k for _ in range(count)] for k in range(n)]


def test_the_phases_give_means_and_the_proximity_maxima():
    phases = cal.PhaseSamples(
        nothing_near=samples(80), obstacle_around=samples(2000),
        lamp_off=samples(3900), black_floor=samples(310, 3), white_floor=samples(950, 3))
    result = cal.calibration_from_phases('epuck_07', phases)
    assert result.proximity_min == (82.0,) * 8 and result.proximity_max == (2004.0,) * 8
    assert result.light_base == (4096 - 3902.0,) * 8
    assert result.ground_black == (312.0,) * 3 and result.ground_white == (952.0,) * 3


def test_swapped_floors_are_refused_naming_the_sensor():
    phases = cal.PhaseSamples(samples(80), samples(2000), samples(3900), samples(950, 3),
                              samples(310, 3))
    with pytest.raises(CalibrationError, match='ground: sensor 0 has its low bound 952.0'):
        cal.calibration_from_phases('epuck_07', phases)


def test_a_phase_without_samples_is_named():
    phases = cal.PhaseSamples(samples(80), samples(2000), [], samples(310, 3), samples(950, 3))
    with pytest.raises(CalibrationError, match='phase lamp_off recorded no sample'):
        cal.calibration_from_phases('epuck_07', phases)


def test_the_file_round_trips(tmp_path):
    phases = cal.PhaseSamples(samples(80), samples(2000), samples(3900), samples(310, 3),
                              samples(950, 3))
    written = cal.calibration_from_phases('epuck_07', phases)
    path = tmp_path / 'epuck_07.yaml'
    path.write_text(cal.calibration_to_text(written))
    assert cal.load_calibration(path) == written
    assert cal.calibration_path(tmp_path, 'epuck_07') == path


def test_no_file_means_the_defaults():
    assert cal.load_calibration('') is DEFAULT_CALIBRATION
    assert cal.load_calibration(None) is DEFAULT_CALIBRATION


@pytest.mark.parametrize('text, message', [
    ('[1, 2]', 'expected a mapping with robot, proximity, light and ground'),
    ('proximity: {min: [1], max: [2]}\nlight: {base: [1]}\n', 'field ground: missing'),
    ('robot: a\nproximity: {min: [1,1,1,1,1,1,1,1], max: [2,2,2,2,2,2,2,2]}\n'
     'light: {base: [1,1,1,1,1,1,1,1]}\nground: {black: [1,1,1], white: [2,2,2]}\nextra: 1\n',
     'field extra: unknown'),
    ('proximity: {min: [1,1,1,1,1,1,1,1], max: [2,2,2,2,2,2,2,x]}\n'
     'light: {base: [1,1,1,1,1,1,1,1]}\nground: {black: [1,1,1], white: [2,2,2]}\n',
     "field proximity.max: expected a list of numbers, got \\[2, 2, 2, 2, 2, 2, 2, 'x'\\]"),
    ('proximity: {min: [1,1,1,1,1,1,1,1], max: [2,2,2,2,2,2,2,2]}\n'
     'light: {base: [1,1,1,1,1,1,1]}\nground: {black: [1,1,1], white: [2,2,2]}\n',
     'light_base: expected 8 finite numbers'),
    ('proximity: {min: [1,1,1,1,1,1,1,1], max: [2,2,2,2,2,2,2,2]}\n'
     'light: {base: [1,1,1,1,1,1,1,5000]}\nground: {black: [1,1,1], white: [2,2,2]}\n',
     'light: sensor 7 has its low bound 5000.0 not below its high bound 4096.0'),
    ('proximity: [', 'line 1'),
])
def test_a_malformed_file_is_one_line_naming_file_and_field(tmp_path, text, message):
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(CalibrationError, match=message) as caught:
        cal.load_calibration(path)
    assert str(caught.value).startswith(str(path)) and '\n' not in str(caught.value)


def test_a_missing_file_is_one_line(tmp_path):
    with pytest.raises(CalibrationError, match='cannot read the file') as caught:
        cal.load_calibration(tmp_path / 'epuck_99.yaml')
    assert 'epuck_99.yaml' in str(caught.value) and '\n' not in str(caught.value)
