"""The ``segslip`` script's entry point: the termination signals are handled from the
first moment (``segslip._process``), before the command line's modules load."""

import sys


def main() -> None:
    """Install the signal handlers, then run the command line (``segslip.cli.main``)."""
    from . import _process

    try:
        _process.install_signal_handlers()
        from .cli import main as run

        run()
    except KeyboardInterrupt as error:  # a signal that reached here (while loading, or past a handler): one line
        _process.say_interrupted(error)
        sys.exit(_process.exit_code(error))
