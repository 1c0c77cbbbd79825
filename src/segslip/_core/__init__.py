"""The compiled core of segslip: numba functions on plain floats and arrays.

Nothing in this sub-package imports from the layers above it (legs, stride, gaits,
sweep, store, plots, cli); the import-linter contract in ``pyproject.toml`` enforces it.
"""
