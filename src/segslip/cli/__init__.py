"""The ``segslip`` command line (typer): one module per command group."""

from ._app import app, run

__all__ = ["app", "run"]
