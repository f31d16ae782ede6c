"""The compiled kernels read their tables, readings, state and inputs by name, not by position.

A kernel that reads `tables[6]` or numbers its inputs with `range(8)` breaks silently when a
table or an input is added in the middle; the records (`trees.TreeTables`,
`input_processing.ReadingArrays`, ...) and the constants derived from `ModuleInputs`' fields
and `INPUT_NAMES` cannot drift from what they name.
"""

from __future__ import annotations

from pathlib import Path
import re

from maple_controller.input_processing import MODULE_INPUT_FIELDS
from maple_controller.software import neural_network
from maple_design.execution import modules
from support.repository import ROOT

KERNEL_FOLDERS = (ROOT / 'src' / 'maple_design' / 'maple_design' / 'execution',
                  ROOT / 'src' / 'maple_controller' / 'maple_controller' / 'execution')
POSITIONAL = re.compile(
    r'\b(?:tables|readings|state|histories)\[:?\d'  # a record read by number
    r'|\bnetwork_input\[:?[1-9]'  # a network input by number ([0]: the sum's first term)
    r'|^\s*\(?[A-Z_, ]+_INPUTS?\b.*= range\(\d+\)')  # input constants numbered by hand


def positional_reads(folder: Path) -> list[str]:
    """Return 'file:line: text' for each positional read in the Python files under `folder`."""
    return [f'{path.relative_to(ROOT)}:{number}: {line.strip()}'
            for path in sorted(folder.rglob('*.py'))
            for number, line in enumerate(path.read_text(encoding='utf-8').splitlines(), 1)
            if POSITIONAL.search(line)]


def test_kernels_read_no_table_reading_or_input_by_position() -> None:
    hits = [hit for folder in KERNEL_FOLDERS for hit in positional_reads(folder)]
    assert not hits, 'positional reads:\n' + '\n'.join(hits)


def test_the_pattern_catches_positional_reads(tmp_path: Path) -> None:
    (tmp_path / 'kernel.py').write_text(
        'a = tables[2]\nb = readings[3]\nc = tables[:6]\nd = network_input[19]\n'
        '(X_INPUT, Y_INPUT) = range(2)\nshape = tables.node_type.shape[1]\n'
        'first = weights[0] * network_input[0]\n', encoding='utf-8')
    lines = (tmp_path / 'kernel.py').read_text(encoding='utf-8').splitlines()
    assert [line for line in lines if POSITIONAL.search(line)] == lines[:5]


def test_module_input_constants_are_the_fields_of_module_inputs() -> None:
    named = {'proximity_value': modules.PROXIMITY_VALUE_INPUT,
             'proximity_angle_rad': modules.PROXIMITY_ANGLE_INPUT,
             'light_value': modules.LIGHT_VALUE_INPUT,
             'light_angle_rad': modules.LIGHT_ANGLE_INPUT, 'floor': modules.FLOOR_INPUT,
             'neighbour_count': modules.NEIGHBOUR_COUNT_INPUT,
             'attraction_x': modules.ATTRACTION_X_INPUT,
             'attraction_y': modules.ATTRACTION_Y_INPUT}
    assert [named[name] for name in MODULE_INPUT_FIELDS] == list(range(len(named)))
    assert modules.NUM_MODULE_INPUTS == len(MODULE_INPUT_FIELDS)


def test_network_input_starts_are_where_input_names_put_them() -> None:
    names = neural_network.INPUT_NAMES
    assert names[neural_network.FIRST_PROXIMITY_INPUT:neural_network.FIRST_LIGHT_INPUT] == \
        tuple(f'proximity_{k}' for k in range(8))
    assert names[neural_network.FIRST_LIGHT_INPUT:neural_network.FIRST_GROUND_INPUT] == \
        tuple(f'light_{k}' for k in range(8))
    assert names[neural_network.FIRST_GROUND_INPUT:neural_network.NEIGHBOUR_COUNT_INPUT] == \
        tuple(f'ground_{k}' for k in range(3))
    assert names[neural_network.FIRST_PROJECTION_INPUT:] == \
        tuple(f'rab_projection_{k}' for k in range(4))
