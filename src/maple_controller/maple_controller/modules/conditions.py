"""The six conditions, batched: module inputs and parameters to a Bernoulli outcome per robot.

docs/reference-model.md, "Conditions". Each condition is a probability (a pure function of
the inputs and parameters) and one Bernoulli draw on `Stream.CONDITION_PROBABILITY`.

Independence of draws: a draw is keyed by (seed, robot, step, draw). The executor gives
every place where a condition can be evaluated in a control software its own `draw` index
(for example the child index of a Maple tree's root, or state * 4 + transition for a PFSM),
so two conditions evaluated by the same robot in the same step use different numbers, while
re-running the same step gives the same outcome whatever the batch.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from maple_controller.input_processing import IntArray, ModuleInputs
from maple_controller.modules.catalogue import Condition, ModuleProfile
from maple_controller.validation import FloatArray

GRAY_FLOOR_ABOVE = 0.1
"""Gray floor fires for floor values strictly between this and `WHITE_FLOOR_FROM`."""

WHITE_FLOOR_FROM = 0.95
"""White floor fires for floor values from this up."""

UNSIGNED_WRAP = float(2**32)
"""The 2018 code computes xi - n in unsigned 32-bit arithmetic: a negative result wraps."""

(_BLACK_FLOOR, _GRAY_FLOOR, _WHITE_FLOOR, _NEIGHBOUR_COUNT, _INVERTED_NEIGHBOUR_COUNT,
 _FIXED_PROBABILITY) = (int(condition) for condition in Condition)  # enum reads are slow

NO_FLOOR_CONDITION = len(Condition)
"""`floor_condition` of a floor value that no floor condition fires for (no condition's code)."""


def neighbour_count_probability(
    inputs: ModuleInputs, p: FloatArray, w: FloatArray, profile: ModuleProfile,
) -> FloatArray:
    """Return z(n) = 1 / (1 + exp(eta (xi - n))), n the neighbour count this step.

    xi is stored as an unsigned integer (truncated). With `unsigned_neighbour_arithmetic`
    (`automode-bt-2018`), xi - n wraps to xi - n + 2**32 when n > xi, which makes z = 0
    for any eta > 0 (and 0.5 for eta = 0).

    Args:
        inputs: module inputs, shape (...).
        p: (...) xi, integers in [0, 10].
        w: (...) float64 eta in [0, 20].
        profile: the module profile.

    Returns:
        (...) float64 probability.
    """
    xi = np.trunc(np.asarray(p, dtype=np.float64))
    difference = xi - inputs.neighbour_count
    if profile.unsigned_neighbour_arithmetic:
        difference = np.where(difference < 0.0, difference + UNSIGNED_WRAP, difference)
    with np.errstate(over='ignore', under='ignore'):
        return 1.0 / (1.0 + np.exp(np.asarray(w, dtype=np.float64) * difference))


def condition_probability(
    codes: ArrayLike, inputs: ModuleInputs, p: FloatArray, w: FloatArray, profile: ModuleProfile,
) -> FloatArray:
    """Return each entry's probability under its own condition, in one pass over all entries.

    Equal element for element to `probability_function(codes[i])` of that entry: the floor
    conditions and the fixed probability give p where they hold (else 0), the neighbour
    counts z(n) or 1 - z(n). A code that is no condition (`NO_MODULE`) gives 0.

    Args:
        codes: (...) int64 `Condition` codes, broadcasting with the inputs.
        inputs: module inputs, shape (...).
        p: (...) float64, the parameter `p` of each entry's condition.
        w: (...) float64, the parameter `w`.
        profile: the module profile.

    Returns:
        (...) float64 probability.
    """
    passes = (codes == floor_condition(inputs.floor, profile)) | (codes == _FIXED_PROBABILITY)
    probability = np.where(passes, np.asarray(p, dtype=np.float64), 0.0)
    counts = codes == _NEIGHBOUR_COUNT
    inverted = codes == _INVERTED_NEIGHBOUR_COUNT
    if (counts | inverted).any():
        z = neighbour_count_probability(inputs, p, w, profile)
        probability = np.where(counts, z, np.where(inverted, 1.0 - z, probability))
    return probability


def floor_condition(floor: FloatArray, profile: ModuleProfile) -> IntArray:
    """Return the code of the floor condition each floor value fires, or `NO_FLOOR_CONDITION`.

    At most one does: black (floor <= the profile's threshold, at most 0.1), gray
    (0.1 < floor < 0.95) or white (floor >= 0.95); a value between a threshold of 0.01 and
    0.1 fires none, and so does NaN.

    Args:
        floor: (...) float64 floor values.
        profile: the module profile (black threshold).

    Returns:
        (...) int64 `Condition` codes.
    """
    gray_or_none = np.where(floor > GRAY_FLOOR_ABOVE, _GRAY_FLOOR, NO_FLOOR_CONDITION)
    return np.where(floor <= profile.black_floor_threshold, _BLACK_FLOOR,
                    np.where(floor >= WHITE_FLOOR_FROM, _WHITE_FLOOR, gray_or_none))
