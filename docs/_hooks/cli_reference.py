"""mkdocs hook: the click command behind the ``segslip`` typer app, for mkdocs-click.

mkdocs-click documents a ``click.Command`` found at ``module:attribute``; the typer app
becomes one through ``typer.main.get_command``. This hook registers a tiny module
``segslip_cli_reference`` holding it, so the CLI page is generated offline from the same
object ``segslip --help`` prints, with nothing run in a subprocess.
"""

import sys
import types

MODULE = "segslip_cli_reference"


def on_config(config, **kwargs):
    import typer

    from segslip.cli import app

    module = types.ModuleType(MODULE)
    module.command = typer.main.get_command(app)
    sys.modules[MODULE] = module
    return config
