"""Tests of segslip explore (a package, so its conftest does not shadow tests/conftest.py)."""
