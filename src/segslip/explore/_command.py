"""``segslip explore [STORE]``: registered on the command line through the
``segslip.commands`` entry point. Imports only typer here, so ``segslip --help`` stays
fast; Panel, Bokeh and numba load when the command runs."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from .._process import exit_code, exit_now, noted

EXIT_BAD_INPUT = 2


def _fail(message: str) -> None:
    """Bad input: one line on stderr, exit 2 (as every segslip command)."""
    typer.echo(f"segslip: error: {message}", err=True)
    raise typer.Exit(EXIT_BAD_INPUT)


def explore_command(
    store: Annotated[Optional[Path], typer.Argument(help="A sweep store over segment_ratio x knee_angle "
                                                         "(segslip sweep SPEC --out STORE); "
                                                         "default: compute the plane live.")] = None,
    port: Annotated[Optional[int], typer.Option("--port", help="TCP port on 127.0.0.1 (default: a free one).")] = None,
    open_browser: Annotated[bool, typer.Option("--open", help="Open the page in the default browser.")] = False,
) -> None:
    """The design plane in the browser: click a design and watch it run (docs/explore.md)."""
    if port is not None and not 0 < port < 65536:
        _fail(f"--port must be in 1..65535, got {port}")
    if store is not None and not store.exists():
        _fail(f"STORE {str(store)!r} does not exist")
    from ._server import start

    try:
        running = start(store, port=port, open_browser=open_browser, threaded=True)
    except ValueError as error:
        _fail(str(error))
    except OSError as error:  # the port is taken
        _fail(f"--port {port}: cannot listen on 127.0.0.1 ({error.strerror or error})")
    # SIGTERM and SIGHUP raise a KeyboardInterrupt too (segslip._process, installed by
    # the command line's entry point), which also ends the process if stopping hangs
    try:
        with noted(lambda: "segslip explore stopped"):  # which prints the interrupted line
            # inside the block: a Ctrl-C as soon as the address shows still stops the page
            typer.echo(f"segslip explore: serving {running.url} (Ctrl-C stops)")
            while running.server.is_alive():  # short joins: a signal is handled between them
                running.server.join(0.5)
    except KeyboardInterrupt as error:
        running.stop()
        # the page's threads may be in the middle of a solve or a warm-up compile, which
        # nobody will read now: the process ends without waiting for them
        exit_now(exit_code(error))
    running.stop()


def register(app: typer.Typer) -> None:
    """Add ``explore`` to the segslip app (the ``segslip.commands`` entry point)."""
    app.command("explore")(explore_command)
