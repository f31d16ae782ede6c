"""Put the repository's `bench/` on the import path, for the experiments that time designs.

`irace_comparison` times a design run as `bench/bench_race_overhead.py` does
(`timed_design`), so the comparison and the benchmark time the same thing. Import this module
before any bench module; it changes nothing when `bench/` is on the path already.
"""

from __future__ import annotations

from pathlib import Path
import sys

BENCH = Path(__file__).resolve().parents[1] / 'bench'
"""The benchmarks' folder, beside this one at the repository root."""

if str(BENCH) not in sys.path:
    sys.path.append(str(BENCH))
