"""What every kind's compiled tables share: integer arrays, the absent-module code, errors.

Each kind of control software (trees, state machines, networks) compiles a batch, one
software per episode, into read-only tables padded to the batch's largest software.
Everything an executor keys random draws by (node, state and transition indices) depends on
the software alone, never on the padding, so an episode's tables do the same work in any
batch it is compiled in.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from maple_controller.modules.catalogue import Behaviour, module_spec
from maple_controller.software.parameters import ParameterValues, SoftwareError

IntArray = NDArray[np.int64]

NO_MODULE = -1
"""Module code of a node that is not a leaf, of padding, and of an absent transition."""


class CompileError(SoftwareError):
    """A batch that cannot be compiled: empty, of mixed kinds, or not control software."""


def frozen_table(array: NDArray) -> NDArray:
    """Return `array` made read-only: compiled tables never change once built."""
    array.setflags(write=False)
    return array


def module_parameter(values: ParameterValues, name: str) -> float:
    """Return the parameter `name` of a module's values, 0 where the module has none."""
    return dict(values).get(name, 0.0)


def behaviour_parameter(behaviour: Behaviour, values: ParameterValues) -> float:
    """Return a behaviour's one parameter (rwm, att or rep), 0 for those without one."""
    spec = module_spec(behaviour)
    return module_parameter(values, spec.parameters[0].name) if spec.parameters else 0.0
