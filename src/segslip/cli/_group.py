"""The ``segslip`` command group and its subgroups: the one place bad input becomes one
line on stderr and exit code 2, and how a command is put on a group.

Bad input (a ValueError from any command, a parse error of typer, a filesystem error on
a path given on the command line) is one line on stderr and exit code 2. A signal that
ends a running command (Ctrl-C, SIGTERM, SIGHUP) is one ``segslip: interrupted
(SIGNAL)`` line and exit code 128 + the signal's number (``segslip._process``); the
script's entry point (``segslip._entry``) says the same of a signal that arrives outside
a command.
"""

from __future__ import annotations

import errno
import inspect
import sys
from typing import Any, Callable, Sequence

import typer
from typer.core import TyperGroup

from .._process import exit_code, say_interrupted
from ._given import recorded

EXIT_BAD_INPUT = 2
EXIT_NO_FIXED_POINT = 3
#: no design of an optimisation is admissible: the same code as "no gait", since both are an answer, not an error
EXIT_NOTHING_ADMISSIBLE = 3


def fail(message: str) -> None:
    """Bad input: raise the ValueError that ``SegslipGroup`` reports as one line on
    stderr and exit code 2 (the one place that does).

    Parameters
    ----------
    message : str
        What is wrong, naming what the user typed and what is valid.

    Raises
    ------
    ValueError
        Always.

    Examples
    --------
    >>> fail("--out 'x.txt': the file must end in .csv or .json")
    Traceback (most recent call last):
        ...
    ValueError: --out 'x.txt': the file must end in .csv or .json
    """
    raise ValueError(message)


def one_line(text: str) -> str:
    """``text`` with every run of whitespace (newlines included) made one space.

    Parameters
    ----------
    text : str
        A message.

    Returns
    -------
    str

    Examples
    --------
    >>> one_line("Choose from:\\n\\ta,\\n\\tb")
    'Choose from: a, b'
    """
    return " ".join(str(text).split())


def _os_error_line(error: OSError) -> str:
    where = f": {error.filename!s}" if error.filename else ""
    return f"{error.strerror or error}{where}"


def _usage_line(error: Exception) -> str:
    """A typer/click parse error as one line, naming the command and its --help."""
    context = getattr(error, "ctx", None)
    where = context.command_path if context is not None else "segslip"
    hint = f" (see '{where} --help')" if context is not None else ""
    return f"{where}: error: {one_line(error.format_message())}{hint}"  # type: ignore[attr-defined]


class SegslipGroup(TyperGroup):
    """The root command group: the one place bad input becomes one line and exit code 2.

    It records the argument list (to name the flag the user typed), runs typer without
    its multi-line error boxes (``standalone_mode=False``) and turns

    * a typer/click parse error (unknown option, missing value, ...) into one line and
      exit code 2;
    * a ``ValueError`` raised by a command (the library's bad-input error) into one line
      and exit code 2;
    * an ``OSError`` on a path of the command line (read-only, disk full, not a folder)
      into one line and exit code 2;
    * Ctrl-C, SIGTERM and SIGHUP while a command runs into one ``segslip: interrupted
      (SIGNAL)`` line (with what to do next, e.g. a sweep's exact resume command) and
      exit code 128 + the signal's number (130, 143, 129), without a traceback
      (``segslip._process``). It is caught here because typer would turn it into exit
      code 130 with no line; one arriving outside a command reaches ``segslip._entry``.

    Any other exception is a bug and keeps its traceback.
    """

    def main(self, args: Sequence[str] | None = None, prog_name: str | None = None,
             complete_var: str | None = None, standalone_mode: bool = True, **extra: Any) -> Any:
        """Run the command line; exit (or, with ``standalone_mode=False``, return) its code.

        The script's entry point (``segslip._entry``) asks for the code and ends the
        process itself; ``typer.testing.CliRunner`` reads it from the exit.

        Parameters
        ----------
        args : sequence of str, optional
            The arguments (default ``sys.argv[1:]``).
        prog_name, complete_var, **extra
            As for ``click.Command.main``.
        standalone_mode : bool
            Exit the process with the code (True) or return it.

        Returns
        -------
        int
            The exit code (only with ``standalone_mode=False``).
        """
        argv = list(sys.argv[1:] if args is None else args)
        with recorded(argv):
            code = self._run(argv, prog_name, complete_var, extra)
        if standalone_mode:
            sys.exit(code)
        return code

    def _run(self, argv: list[str], prog_name: str | None, complete_var: str | None, extra: dict) -> int:
        try:
            result = super().main(args=argv, prog_name=prog_name, complete_var=complete_var,
                                  standalone_mode=False, **extra)
        except typer.TyperException as error:
            if type(error).__name__ == "NoArgsIsHelpError":  # bare `segslip` / `segslip plot`: the help
                typer.echo(error.format_message(), err=True)
                return EXIT_BAD_INPUT
            typer.echo(_usage_line(error), err=True)
            return EXIT_BAD_INPUT
        except typer.Abort:
            typer.echo("segslip: aborted", err=True)
            return 1
        return result if isinstance(result, int) and not isinstance(result, bool) else 0

    def get_help_option(self, ctx: typer.Context) -> Any:
        """The ``--help`` option, defaulting to False rather than None: typer converts a
        None through pydantic, whose import alone takes longer than printing the help of
        a subcommand (``segslip CMD --help`` passes through this group)."""
        option = super().get_help_option(ctx)
        if option is not None and option.default is None:
            option.default = False
        return option

    def invoke(self, ctx: typer.Context) -> Any:
        """Invoke the chosen command; its bad input and Ctrl-C end as one line."""
        try:
            return super().invoke(ctx)
        except ValueError as error:
            typer.echo(f"segslip: error: {one_line(error)}", err=True)
            raise typer.Exit(EXIT_BAD_INPUT) from None
        except KeyboardInterrupt as error:  # here, or typer makes it a silent exit 130
            say_interrupted(error)
            raise typer.Exit(exit_code(error)) from None
        except OSError as error:
            if error.errno == errno.EPIPE:  # the reader went away (`segslip ... | head`)
                raise typer.Exit(1) from None
            typer.echo(f"segslip: error: {one_line(_os_error_line(error))}", err=True)
            raise typer.Exit(EXIT_BAD_INPUT) from None


def add_command(app: typer.Typer, name: str, command: Callable) -> None:
    """Register ``command`` on ``app`` as ``name``, its help being its docstring up to
    the form feed that starts the numpydoc sections (what ``--help`` and the docs'
    CLI page show).

    Parameters
    ----------
    app : typer.Typer
        The app or a subgroup.
    name : str
        The command's name.
    command : callable
        The command function.

    Examples
    --------
    >>> demo = typer.Typer()
    >>> def hello():
    ...     "Say hello.\f Parameters: none."
    >>> add_command(demo, "hello", hello)
    >>> demo.registered_commands[0].help
    'Say hello.'
    """
    summary = inspect.cleandoc((command.__doc__ or "").split("\f", 1)[0])
    app.command(name, help=summary)(command)


def command_group(help: str) -> typer.Typer:
    """A new group of commands (``segslip``, ``segslip plot``) that reports bad input as
    every segslip command does (``SegslipGroup``) and shows its help when given no command.

    Parameters
    ----------
    help : str
        One line for ``--help``.

    Returns
    -------
    typer.Typer

    Examples
    --------
    >>> command_group("Figures.").info.no_args_is_help
    True
    """
    return typer.Typer(cls=SegslipGroup, add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                       pretty_exceptions_enable=False, help=help)
