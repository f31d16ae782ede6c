"""docs/architecture.md names real homes, and names every module of the compiled form.

The table of where each concept lives is how a maintainer finds code; a renamed or deleted
module would leave it pointing nowhere. The compiled form (`maple_design/execution/`) is the
robot's semantics a second time, so each of its modules must appear there too.
"""

from __future__ import annotations

from pathlib import Path
import re

from support.repository import ROOT

ARCHITECTURE = ROOT / 'docs' / 'architecture.md'
COMPILED_FORM = ROOT / 'src' / 'maple_design' / 'maple_design' / 'execution'
PACKAGE_PATH = re.compile(r'^maple_(?:controller|sim|tracking|design)/')


def source_path(package_path: str) -> Path:
    """Return where `maple_x/...` lives in the repository (src/maple_x/maple_x/...)."""
    package = package_path.split('/', 1)[0]
    return ROOT / 'src' / package / package_path


def named_homes(text: str) -> list[str]:
    """Return every path the home cells of the tables in `text` name, as `maple_x/...`.

    A home cell names a folder or file first; file names in parentheses after a folder are
    inside it (`maple_controller/software/` (`dot.py`)); other names (classes) are skipped.
    """
    homes = []
    for line in text.splitlines():
        if not line.startswith('|') or line.startswith('|---'):
            continue
        home = line.strip().strip('|').split(' | ')[-1]
        folder = None
        for name in re.findall(r'`([^`]+)`', home):
            if PACKAGE_PATH.match(name):
                homes.append(name)
                folder = name if name.endswith('/') else folder
            elif folder is not None and re.fullmatch(r'[\w/]+\.py', name):
                homes.append(folder + name)
    return homes


def test_every_home_the_architecture_names_exists():
    homes = named_homes(ARCHITECTURE.read_text(encoding='utf-8'))
    assert len(homes) > 40
    missing = [home for home in homes if not source_path(home).exists()]
    assert not missing, f'docs/architecture.md names homes that do not exist: {missing}'


def test_every_module_of_the_compiled_form_has_its_row():
    homes = set(named_homes(ARCHITECTURE.read_text(encoding='utf-8')))
    modules = [f'maple_design/execution/{path.name}' for path in sorted(COMPILED_FORM.glob('*.py'))
               if path.name != '__init__.py']
    assert modules and not [module for module in modules if module not in homes]


def test_homes_are_read_from_folders_files_and_parentheses():
    text = ('| concept | home |\n|---|---|\n'
            '| a | `maple_controller/software/` (`dot.py`, `Tree`) |\n'
            '| b | `maple_sim/jit.py`, `maple_sim/poses.py` |\n')
    assert named_homes(text) == ['maple_controller/software/', 'maple_controller/software/dot.py',
                                 'maple_sim/jit.py', 'maple_sim/poses.py']
