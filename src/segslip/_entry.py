"""The ``segslip`` script's entry point, the one place that installs the signal handlers
and ends the process: the termination signals are handled from the first moment
(``segslip._process``), before the command line's modules load."""

import sys


def main() -> None:
    """Install the signal handlers, run the command line (``segslip.cli.run``) and end the
    process with its exit code: 0, 1, 2 for bad input, 3 for no fixed point, 128 + the
    number of the signal that ended the command (130, 143, 129), after one line.

    Examples
    --------
    ``segslip --help``; ``python -m segslip fixedpoint --json``
    """
    from . import _process

    try:
        _process.install_signal_handlers()
        from .cli import run

        code = run()
    except KeyboardInterrupt as error:  # a signal outside a command (while loading, parsing): one line too
        _process.say_interrupted(error)
        code = _process.exit_code(error)
    except SystemExit as done:  # click's own exit (a broken pipe while the help is printed)
        code = done.code
    except Exception as error:
        interrupt = _process.as_interrupt(error)
        if interrupt is error:
            raise
        _process.say_interrupted(interrupt)
        code = _process.exit_code(interrupt)
    if _process.interrupted():
        # a command a signal ended has unwound and said so: it ends here, with its code,
        # not through the interpreter's finalisation (which can end it by the signal again)
        _process.exit_now(code if isinstance(code, int) else 1)
    sys.exit(code)
