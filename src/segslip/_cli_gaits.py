"""CLI commands of segslip.gaits (registered on the main app by ``segslip.cli``)."""

import typer


def register(app: typer.Typer) -> None:
    """Add this module's commands to the app."""
