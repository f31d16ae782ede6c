"""The controller benches run end to end on tiny arguments, and find both sides equal."""

from __future__ import annotations

import subprocess
import sys

import pytest

from support.repository import ROOT

TINY_RUNS = {
    'bench_controller': ['--steps', '2'],
    'bench_mixed_controller': ['--steps', '2', '--repeats', '1', '--episodes', '3'],
    'bench_compiled_controller': ['--steps', '2', '--repeats', '1', '--episodes', '2',
                                  '--episode-steps', '2'],
}


@pytest.mark.slow
@pytest.mark.parametrize('bench', sorted(TINY_RUNS))
def test_the_bench_runs_and_its_sides_agree(bench: str):
    result = subprocess.run([sys.executable, str(ROOT / 'bench' / f'{bench}.py'),
                             *TINY_RUNS[bench]], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    assert 'False' not in result.stdout, result.stdout
