"""Compile EvoStick networks, one per episode, into weight tables."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from maple_controller.execution.tables import frozen_table
from maple_controller.software.neural_network import NeuralNetwork, NUM_INPUTS, NUM_OUTPUTS
from maple_controller.validation import FloatArray


@dataclass(frozen=True, eq=False)
class CompiledNetworks:
    """A batch of EvoStick networks.

    Attributes:
        input_weights: (B, 2, 24) float64, one row per output (left wheel, right wheel).
        biases: (B, 2) float64.
    """

    input_weights: FloatArray
    biases: FloatArray

    @property
    def num_episodes(self) -> int:
        """B."""
        return int(self.biases.shape[0])


def compile_networks(networks: Sequence[NeuralNetwork]) -> CompiledNetworks:
    """Compile EvoStick networks, one per episode.

    Args:
        networks: B networks.

    Returns:
        The batch's `CompiledNetworks`.
    """
    weights = np.array([network.input_weights for network in networks], dtype=np.float64)
    biases = np.array([network.biases for network in networks], dtype=np.float64)
    return CompiledNetworks(
        input_weights=frozen_table(weights.reshape(len(networks), NUM_OUTPUTS, NUM_INPUTS)),
        biases=frozen_table(biases.reshape(len(networks), NUM_OUTPUTS)))
