"""The ``segslip`` command line (typer): the app, its root options, and the command
modules registered on it.

Each command module (``_stride``, ``_gaits``, ...) holds the commands of one concept and
a ``register(app)`` function; ``COMMAND_MODULES`` lists them. They share ``_group`` (the
command group, the exit codes, ``add_command``), ``_options`` (the declared options),
``_given`` (what the user typed, as one ``Given``) and ``_io`` (paths and printing), and
never import this module, so the package has no import circle. Bad input is one line on
stderr and exit code 2 (``_group.SegslipGroup``); numerical failures are results (a
status and a reason), not errors. docs/extending-cli.md is the recipe for a new command.
"""

from __future__ import annotations

import sys
import warnings
from typing import Sequence

import typer

from .._version import __version__
from . import _cost, _export, _front, _gaits, _loads, _plots, _robustness, _stride, _sweep, _viability
from ._group import command_group

#: the modules whose ``register(app)`` adds the app's commands, in the order
#: ``segslip --help`` lists them
COMMAND_MODULES = (_stride, _gaits, _cost, _loads, _sweep, _front, _viability, _robustness, _plots, _export)


def _version_callback(value: bool) -> None:
    if value:
        typer.echo(f"segslip {__version__}")
        raise typer.Exit()


def _root(version: bool = typer.Option(False, "--version", callback=_version_callback, is_eager=True,
                                       help="Print the version and exit.")) -> None:
    """segslip: SLIP running gaits, straight and segmented legs, cost of locomotion."""


def build_app() -> typer.Typer:
    """A new ``segslip`` app: the root options, the commands of ``COMMAND_MODULES``, then
    those of the ``segslip.commands`` entry points.

    Returns
    -------
    typer.Typer
    """
    built = command_group("Periodic running gaits of spring-legged robots and their energetic cost.")
    built.callback()(_root)
    # each concept's commands live beside it; this module owns only the app
    for module in COMMAND_MODULES:
        module.register(built)
    _register_plugins(built)
    return built


def _register_plugins(built: typer.Typer) -> None:
    # commands of layers the CLI must not import (segslip explore) arrive as entry points
    # of group "segslip.commands"; each is a register(app) function that imports only typer
    from importlib.metadata import entry_points

    for entry in entry_points(group="segslip.commands"):
        entry.load()(built)


app = build_app()


def run(args: Sequence[str] | None = None) -> int:
    """Run the command line and return its exit code: 0, 1, 2 for bad input, 3 for no
    fixed point, 128 + the number of the signal that ended the command (its line printed).

    The body of the ``segslip`` script: its entry point (``segslip._entry.main``) installs
    the signal handlers before this module loads, and ends the process with the code.

    Parameters
    ----------
    args : sequence of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int

    Examples
    --------
    >>> run(["--version"])  # doctest: +ELLIPSIS
    segslip ...
    0
    """
    previous = warnings.showwarning
    warnings.showwarning = _one_line_warning
    try:
        return app(args=args, standalone_mode=False)
    finally:
        warnings.showwarning = previous


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning as the command line shows it: ``segslip: warning: ...``, one line on
    stderr, without Python's file and source line (they name segslip's code, not what
    the user typed)."""
    text = " ".join(str(message).split())
    print(f"segslip: warning: {text}", file=sys.stderr if file is None else file, flush=True)
