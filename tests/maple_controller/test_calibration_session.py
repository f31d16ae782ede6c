"""The guided calibration, its phases fed from a script: what is asked, in what order, what
is recorded, the file written, and the one line of every mistake."""

from __future__ import annotations

import pytest

from maple_controller import calibration as cal
from maple_controller import calibration_session as session
from maple_controller.calibration import CalibrationError, DEFAULT_CALIBRATION
from maple_controller.ros import calibrate_node as command

# What the scripted robot's driver gives in each phase: two samples of raw values.
SCRIPT = {
    'nothing_near': [[90 + k for k in range(8)], [110 + k for k in range(8)]],
    'obstacle_around': [[300] * 8, [2500 + 10 * k for k in range(8)]],
    'lamp_off': [[3900] * 8, [3880] * 8],
    'lamp_on': [[3890] * 7 + [1200], [3890] * 8],
    'black_floor': [[320, 300, 310], [300, 320, 330]],
    'white_floor': [[980, 1000, 990], [1000, 1020, 1010]],
}
SENSORS = {'nothing_near': 'ps', 'obstacle_around': 'ps', 'lamp_off': 'ls', 'lamp_on': 'ls',
           'black_floor': 'gs', 'white_floor': 'gs'}


class ScriptedOperator:
    """Says ready at once, and keeps what it was shown."""

    def __init__(self) -> None:
        self.shown: list[str] = []
        self.instructions: list[str] = []

    def tell(self, text: str) -> None:
        self.shown.append(text)

    def wait_until_ready(self, instruction: str) -> None:
        self.instructions.append(instruction)


class ScriptedRecorder:
    """Gives each phase's scripted samples in turn, checking the group and duration asked."""

    def __init__(self, script: dict, phases: list[str]) -> None:
        self.script, self.phases, self.asked = script, list(phases), []

    def record(self, sensors: str, duration_s: float) -> list[list[float]]:
        phase = self.phases.pop(0)
        assert sensors == SENSORS[phase]
        self.asked.append((phase, duration_s))
        return self.script[phase]


def run(tmp_path, script=SCRIPT, argv=()):
    args = command.parse_arguments(['--robot', 'epuck_03', '--calibration',
                                    str(tmp_path / 'calibration'), *argv])
    phases = [p.name for p in session.calibration_phases('epuck_03', args.ground_module)]
    operator, recorder = ScriptedOperator(), ScriptedRecorder(script, phases)
    return command.run_calibration(args, operator, recorder), operator, recorder


def test_the_phases_are_guided_in_order_and_the_file_holds_their_bounds(tmp_path):
    path, operator, recorder = run(tmp_path, argv=['--still', '2', '--obstacle', '15'])
    assert [phase for phase, _ in recorder.asked] == list(SCRIPT)
    assert [duration for _, duration in recorder.asked] == [2, 15, 2, 2, 2, 2]
    assert operator.instructions[0].startswith('[1/6] Put epuck_03 on the floor')
    assert 'Turn the lamp on' in operator.instructions[3]
    assert path == tmp_path / 'calibration' / 'epuck_03.yaml'
    written = cal.load_calibration(path)
    assert written.robot == 'epuck_03'
    assert written.proximity_min == tuple(100.0 + k for k in range(8))
    assert written.proximity_max == tuple(2500.0 + 10 * k for k in range(8))
    assert written.light_base == (4096 - 3890.0,) * 8
    assert written.ground_black == (310.0, 310.0, 320.0)
    assert written.ground_white == (990.0, 1010.0, 1000.0)
    assert f'wrote {path}' in operator.shown[-1]
    assert command.check(str(tmp_path / 'calibration'), 'epuck_03').startswith(str(path))


def test_without_a_ground_module_there_is_no_floor_phase_and_ground_keeps_the_defaults(
        tmp_path):
    path, operator, recorder = run(tmp_path, argv=['--no-ground-module'])
    assert [phase for phase, _ in recorder.asked] == list(SCRIPT)[:4]
    assert operator.instructions[-1].startswith('[4/4]')
    written = cal.load_calibration(path)
    assert written.ground_black == DEFAULT_CALIBRATION.ground_black
    assert written.ground_white == DEFAULT_CALIBRATION.ground_white


@pytest.mark.parametrize('phase, samples, message', [
    ('lamp_on', [[3895] * 8], 'phase lamp_on: no light sensor read the lamp brighter'),
    ('lamp_on', [], 'phase lamp_on recorded no sample'),
    ('nothing_near', [], 'phase nothing_near recorded no sample'),
    ('obstacle_around', [[50] * 8], 'proximity: sensor 0 has its low bound'),
    ('white_floor', [[100, 100, 100]], 'ground: sensor 0 has its low bound'),
])
def test_recordings_that_give_no_bounds_are_one_line_naming_the_phase_or_sensor(
        tmp_path, phase, samples, message):
    with pytest.raises(CalibrationError, match=message) as caught:
        run(tmp_path, script={**SCRIPT, phase: samples})
    assert '\n' not in str(caught.value)
    assert not (tmp_path / 'calibration' / 'epuck_03.yaml').exists()


def test_an_unwritable_folder_is_one_line(tmp_path):
    (tmp_path / 'calibration').write_text('a file, not a folder')
    with pytest.raises(command.UsageError, match='calibration/epuck_03.yaml: cannot write'):
        run(tmp_path)


@pytest.mark.parametrize('argv, message', [
    ([], 'the following arguments are required: --robot'),
    (['--robot', 'a/b'], '--robot: expected a robot name'),
    (['--robot', 'a', '--still', '0'], '--still: expected a duration > 0 s'),
    (['--robot', 'a', '--obstacle', 'x'], "argument --obstacle: invalid float value: 'x'"),
    (['--robot', 'a', '--colour'], 'unrecognized arguments: --colour'),
])
def test_a_bad_command_line_is_one_line_and_exit_status_2(capsys, argv, message):
    assert command.main(argv) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and message in err and err.startswith('calibrate: ')


def test_check_names_a_missing_or_malformed_file_in_one_line(tmp_path, capsys):
    assert command.main(['--robot', 'epuck_09', '--calibration', str(tmp_path), '--check']) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'epuck_09.yaml' in err and 'cannot read' in err
    (tmp_path / 'epuck_09.yaml').write_text('proximity: {min: [1]}\n')
    assert command.main(['--robot', 'epuck_09', '--calibration', str(tmp_path), '--check']) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'epuck_09.yaml: field light: missing' in err


def test_check_refuses_another_robots_file(tmp_path, capsys):
    (tmp_path / 'epuck_09.yaml').write_text(cal.calibration_to_text(
        cal.Calibration('epuck_02', *[getattr(DEFAULT_CALIBRATION, f) for f in (
            'proximity_min', 'proximity_max', 'light_base', 'ground_black', 'ground_white')])))
    assert command.main(['--robot', 'epuck_09', '--calibration', str(tmp_path), '--check']) == 2
    assert "the file is epuck_02's, not epuck_09's" in capsys.readouterr().err
