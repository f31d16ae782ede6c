"""Behaviour trees: compiled to node tables and ticked over (B, N) robots."""
