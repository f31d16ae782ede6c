"""Each package is a real ament_python package: manifest, markers, one version, and lint."""

from __future__ import annotations

import ast
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

import pytest

from support.repository import PACKAGES, ROOT, SRC


def setup_keywords(package: str) -> dict[str, ast.expr]:
    tree = ast.parse((SRC / package / 'setup.py').read_text())
    call = next(node for node in ast.walk(tree)
                if isinstance(node, ast.Call) and getattr(node.func, 'id', '') == 'setup')
    return {keyword.arg: keyword.value for keyword in call.keywords}


@pytest.mark.parametrize('package', PACKAGES)
def test_manifest_is_format_3_ament_python_with_real_dependencies(package):
    manifest = ElementTree.parse(SRC / package / 'package.xml').getroot()
    assert manifest.get('format') == '3'
    assert manifest.findtext('name') == package
    assert manifest.findtext('export/build_type') == 'ament_python'
    depends = {element.text for element in manifest.iter('depend')}
    assert {'rclpy', 'sensor_msgs', 'geometry_msgs', 'std_msgs'} <= depends
    lower = PACKAGES[:PACKAGES.index(package)]
    assert set(lower) <= depends, 'a package depends on every suite package below it'


@pytest.mark.parametrize('package', PACKAGES)
def test_version_is_the_same_in_package_xml_and_setup_py(package):
    manifest = ElementTree.parse(SRC / package / 'package.xml').getroot()
    assert ast.literal_eval(setup_keywords(package)['version']) == manifest.findtext('version')


@pytest.mark.parametrize('package', PACKAGES)
def test_ament_marker_and_script_folder_are_declared(package):
    assert (SRC / package / 'resource' / package).is_file()
    assert f'script_dir=$base/lib/{package}' in (SRC / package / 'setup.cfg').read_text()
    assert f'install_scripts=$base/lib/{package}' in (SRC / package / 'setup.cfg').read_text()


def test_ruff_finds_nothing_in_the_sources_tests_benches_and_experiments():
    result = subprocess.run(
        [sys.executable, '-m', 'ruff', 'check', 'src', 'tests', 'bench', 'experiments'],
        cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
