"""Compiled kernels (Numba): no I/O, no plotting, arrays in and out."""
