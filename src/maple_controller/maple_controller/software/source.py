"""Control software as users give it: an AutoMoDe string, or a file (AutoMoDe text, YAML, XML)."""

from __future__ import annotations

from pathlib import Path

from maple_controller.software import ControlSoftware
from maple_controller.software.automode_string import format_software, parse_software
from maple_controller.software.btcpp_xml import from_btcpp_xml
from maple_controller.software.parameters import SoftwareError
from maple_controller.software.yaml_format import from_yaml_dict
from maple_controller.user_input import InputError, load_yaml, read_text_file

_YAML_SUFFIXES = ('.yaml', '.yml')
_XML_SUFFIXES = ('.xml',)


def load_software(text_or_path: str) -> ControlSoftware:
    """Return the control software an AutoMoDe string or a file holds.

    A file is read by its suffix: `.yaml` / `.yml` as YAML software, `.xml` as a
    BehaviorTree.CPP v4 tree (as the run folder writes it and Groot2 edits it), anything else
    as AutoMoDe text.

    Raises:
        SoftwareError: naming the file (if any) and the token or field at fault, or saying
            that the argument is neither a string nor an existing file.
    """
    text = text_or_path.strip()
    if text.startswith('--'):
        return parse_software(text)
    path = Path(text_or_path)
    if not path.is_file():
        raise SoftwareError(f"'{text_or_path}' is neither an AutoMoDe string (starting with "
                            "--fsm-config, --bt-config or --nn-config) nor a file")
    try:
        text = read_text_file(path)
        if path.suffix in _YAML_SUFFIXES:
            return from_yaml_dict(load_yaml(text, str(path)))
        if path.suffix in _XML_SUFFIXES:
            return from_btcpp_xml(text)
        return parse_software(text.strip())
    except InputError as error:
        raise SoftwareError(str(error)) from None
    except SoftwareError as error:
        raise SoftwareError(f'{path}: {error}') from None


def canonical_string(software: ControlSoftware) -> str:
    """Return the AutoMoDe string of `software` (the form shipped to workers and journals)."""
    return format_software(software)
