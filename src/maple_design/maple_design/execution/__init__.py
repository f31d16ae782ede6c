"""The design's compiled (numba) execution of control software: the batch path's controller."""
