"""EvoStick networks: compiled to weight tables and run over (B, N) robots."""
