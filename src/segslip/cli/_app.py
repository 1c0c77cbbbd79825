"""The ``segslip`` command line (typer): the app, its root options, and the command
modules registered on it.

Each command group lives in its own module (``_stride``, ``_gaits``, ``_cost``,
``_loads``, ``_sweep``, ``_plots``), which imports the shared declarations of
``_options`` and never this module, so the package has no import circle. Bad input
is one line on stderr and exit code 2 (``_options.SegslipGroup``); numerical failures
are results (a status and a reason), not errors.
"""

from __future__ import annotations

import sys

import typer

from .._version import __version__
from . import _cost, _gaits, _loads, _plots, _stride, _sweep, _viability
from .._process import exit_code, install_signal_handlers, say_interrupted
from ._options import SegslipGroup

app = typer.Typer(cls=SegslipGroup, add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                  pretty_exceptions_enable=False,
                  help="Periodic running gaits of spring-legged robots and their energetic cost.")


def _version_callback(value: bool) -> None:
    if value:
        typer.echo(f"segslip {__version__}")
        raise typer.Exit()


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_version_callback, is_eager=True,
                                       help="Print the version and exit.")) -> None:
    """segslip: SLIP running gaits, straight and segmented legs, cost of locomotion."""


def _register_command_modules() -> None:
    # each concept's commands live beside it; this module owns only the app
    for module in (_stride, _gaits, _cost, _loads, _sweep, _plots, _viability):
        module.register(app)
    _register_plugins()


def _register_plugins() -> None:
    # commands of layers the CLI must not import (segslip explore) arrive as entry points
    # of group "segslip.commands"; each is a register(app) function that imports only typer
    from importlib.metadata import entry_points

    for entry in entry_points(group="segslip.commands"):
        entry.load()(app)


_register_command_modules()


def main() -> None:
    """Entry point of the ``segslip`` script.

    Examples
    --------
    ``segslip --help``; ``python -m segslip.cli fixedpoint --json``
    """
    install_signal_handlers()  # SIGTERM and SIGHUP end a command as Ctrl-C does
    try:
        app()
    except KeyboardInterrupt as error:  # before a command ran (while importing): still one line
        say_interrupted(error)
        sys.exit(exit_code(error))


if __name__ == "__main__":
    main()
