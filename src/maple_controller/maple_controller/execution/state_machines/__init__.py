"""Chocolate PFSMs: compiled to state and transition tables and stepped over (B, N) robots."""
