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
        _process.exit_now(_process.exit_code(error))
    except SystemExit as done:
        if _process.interrupted():
            # a command a signal ended has unwound and said so: it ends here, with its code,
            # not through the interpreter's finalisation (which can end it by the signal again)
            _process.exit_now(done.code if isinstance(done.code, int) else 1)
        raise
