"""Every parser of user input, fed hostile input, raises its own error type and nothing else.

Property tests (hypothesis): AutoMoDe strings, YAML control software, missions, irace
parameter files and MCAP recordings, each from valid documents mutated and from noise.
"""

from __future__ import annotations

import importlib.resources

from hypothesis import given, HealthCheck, settings
from hypothesis import strategies as st
import yaml

from maple_controller.software.automode_string import format_software, parse_software
from maple_controller.software.parameters import SoftwareError
from maple_controller.software.yaml_format import from_yaml_dict, to_yaml_dict
from maple_controller.user_input import InputError, load_yaml
from maple_design.methods.grammars import grammar_text
from maple_design.race.parameter_file import ParameterFileError, parse_parameters
from maple_design.recording.mcap_reading import read_recording, Recording, RecordingError
from maple_sim.arena.mission import MissionError, parse_mission
from support.software import any_software

FUZZ = settings(max_examples=60, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])

noise = st.text(st.characters(codec='utf-8'), max_size=200)
yaml_values = st.recursive(
    st.none() | st.booleans() | st.integers(-10**30, 10**30) | st.floats(allow_nan=True)
    | st.text(max_size=12),
    lambda children: st.lists(children, max_size=4)
    | st.dictionaries(st.text(max_size=8), children, max_size=4),
    max_leaves=12)


@st.composite
def mutated_tokens(draw: st.DrawFn, text: str) -> str:
    """`text` with a few of its space-separated tokens dropped, repeated or replaced."""
    tokens = text.split(' ')
    for _ in range(draw(st.integers(1, 4))):
        index = draw(st.integers(0, len(tokens) - 1))
        edit = draw(st.sampled_from(['drop', 'repeat', 'replace', 'swap']))
        if edit == 'drop' and len(tokens) > 1:
            del tokens[index]
        elif edit == 'repeat':
            tokens.insert(index, tokens[index])
        elif edit == 'replace':
            tokens[index] = draw(st.sampled_from(
                ['-1', '1e999', 'nan', '', '--', '999999999999999999999999', '0x10', '--s0',
                 '--nstates', '--btcpp-config', '(', '\x00', '\u00e9', '9' * 60]))
        else:
            other = draw(st.integers(0, len(tokens) - 1))
            tokens[index], tokens[other] = tokens[other], tokens[index]
    return ' '.join(tokens)


def only(error_type: type[BaseException], parse, *args) -> object | None:
    """Call `parse(*args)`: it returns, or raises `error_type` (anything else fails the test)."""
    try:
        return parse(*args)
    except error_type as error:
        assert str(error)
        return None


@FUZZ
@given(data=st.data(), software=any_software())
def test_a_mutated_automode_string_parses_or_is_a_software_error(data, software):
    text = data.draw(mutated_tokens(format_software(software)))
    only(SoftwareError, parse_software, text)


@FUZZ
@given(text=noise)
def test_noise_as_an_automode_string_is_a_software_error(text):
    only(SoftwareError, parse_software, text)


def _set_somewhere(document: object, data: st.DataObject) -> object:
    """Replace one value of a nested document by a drawn YAML value; return the document."""
    if not isinstance(document, (dict, list)) or not document:
        return data.draw(yaml_values)
    keys = list(document) if isinstance(document, dict) else list(range(len(document)))
    key = data.draw(st.sampled_from(keys))
    if data.draw(st.booleans()):
        document[key] = data.draw(yaml_values)
    else:
        document[key] = _set_somewhere(document[key], data)
    return document


@FUZZ
@given(data=st.data(), software=any_software())
def test_an_edited_yaml_software_file_loads_or_is_a_software_error(data, software):
    document = _set_somewhere(to_yaml_dict(software), data)
    text = yaml.safe_dump(document)
    loaded = only(InputError, load_yaml, text, 'fuzz.yaml')
    only(SoftwareError, from_yaml_dict, loaded)


@FUZZ
@given(text=noise)
def test_noise_as_a_yaml_software_file_is_an_input_or_software_error(text):
    try:
        document = load_yaml(text, 'fuzz.yaml')
    except InputError:
        return
    only(SoftwareError, from_yaml_dict, document)


def _shipped_mission(name: str) -> object:
    resource = importlib.resources.files('maple_sim') / 'missions' / f'{name}.yaml'
    return yaml.safe_load(resource.read_text())


@FUZZ
@given(data=st.data(), name=st.sampled_from(['foraging', 'aggregation']))
def test_an_edited_mission_document_parses_or_is_a_mission_error(data, name):
    document = _set_somewhere(_shipped_mission(name), data)
    only(MissionError, parse_mission, document, 'fuzz.yaml', 'fuzz')


@FUZZ
@given(document=yaml_values)
def test_any_document_as_a_mission_is_a_mission_error(document):
    only(MissionError, parse_mission, document, 'fuzz.yaml', 'fuzz')


@FUZZ
@given(data=st.data(), grammar=st.sampled_from(['chocolate', 'maple', 'maple-nd']))
def test_a_mutated_parameter_file_parses_or_is_a_parameter_file_error(data, grammar):
    lines = grammar_text(grammar).splitlines()
    index = data.draw(st.integers(0, len(lines) - 1))
    lines[index] = data.draw(mutated_tokens(lines[index]))
    if data.draw(st.booleans()):
        lines.append(data.draw(st.sampled_from(
            ['[forbidden]', '[global]', 'digits = 99', 'TRUE', '(' * 500 + 'x' + ')' * 500,
             'x "--x " r (0, "' + '-' * 400 + '1")', 'y "--y " i,log (0, 10)'])))
    only(ParameterFileError, parse_parameters, '\n'.join(lines), 'fuzz.txt')


@FUZZ
@given(text=noise)
def test_noise_as_a_parameter_file_is_a_parameter_file_error(text):
    only(ParameterFileError, parse_parameters, text, 'fuzz.txt')


@settings(max_examples=80, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_a_recording_with_flipped_bytes_reads_or_is_a_recording_error(
        small_recording, tmp_path_factory, data):
    original = bytearray(small_recording.read_bytes())
    for _ in range(data.draw(st.integers(1, 8))):
        position = data.draw(st.integers(0, len(original) - 1))
        original[position] = data.draw(st.integers(0, 255))
    if data.draw(st.booleans()):
        original = original[:data.draw(st.integers(0, len(original)))]
    path = tmp_path_factory.mktemp('mutated') / 'mutated.mcap'
    path.write_bytes(bytes(original))
    recording = only(RecordingError, read_recording, path)
    assert recording is None or isinstance(recording, Recording)
