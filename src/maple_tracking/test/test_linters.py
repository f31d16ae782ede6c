"""The linters `colcon test` runs on this package: flake8 and pep257 rules, and the licence.

ament_flake8, ament_pep257 and ament_copyright are not on PyPI, so the same rules run with
ruff from the workspace's virtual environment (pycodestyle, pyflakes, mccabe, quotes, import
order and pydocstyle's google convention, configured in the repository's pyproject.toml), as
tests/architecture does for the whole tree; the licence is checked to be declared alike in
package.xml and setup.py, since the modules carry no copyright headers.
"""

import ast
from pathlib import Path
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

PACKAGE = Path(__file__).resolve().parents[1]


def test_flake8_and_pep257_rules_find_nothing():
    result = subprocess.run([sys.executable, '-m', 'ruff', 'check', '--no-cache', str(PACKAGE)],
                            cwd=PACKAGE, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr


def test_the_licence_is_declared_alike_in_package_xml_and_setup_py():
    manifest = ElementTree.parse(PACKAGE / 'package.xml').getroot()
    tree = ast.parse((PACKAGE / 'setup.py').read_text())
    setup = next(node for node in ast.walk(tree)
                 if isinstance(node, ast.Call) and getattr(node.func, 'id', '') == 'setup')
    declared = {keyword.arg: keyword.value for keyword in setup.keywords}
    assert ast.literal_eval(declared['license']) == manifest.findtext('license') == 'Apache-2.0'
