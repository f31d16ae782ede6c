"""Put the repository's `tests/` on the import path, so benches can import `tests/oracles/`.

A bench that compares the product with a reference implementation (a scalar interpreter, an
object-per-node one) takes that reference from the test-only package `oracles`, the one the
tests check the product against. Import this module before any `oracles` module; it changes
nothing when `tests/` is on the path already (as under pytest).
"""

from __future__ import annotations

from pathlib import Path
import sys

TESTS = Path(__file__).resolve().parents[1] / 'tests'
"""The tests' folder, beside this one at the repository root."""

if str(TESTS) not in sys.path:
    sys.path.append(str(TESTS))
