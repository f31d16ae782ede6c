"""Control software as values (Maple trees, Chocolate PFSMs, EvoStick networks) and its formats."""

from __future__ import annotations

from maple_controller.software.behaviour_tree import BehaviourTree
from maple_controller.software.neural_network import NeuralNetwork
from maple_controller.software.state_machine import StateMachine

ControlSoftware = BehaviourTree | StateMachine | NeuralNetwork
"""Any control software one robot can run."""
