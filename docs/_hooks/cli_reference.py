"""mkdocs hook: the CLI reference page (docs/cli.md), generated from the ``segslip`` typer
app itself, so it always matches ``segslip --help``.

The page's marker line ``<!-- segslip-cli-reference -->`` is replaced by one section per
command: its help, its usage line, and a table of its arguments and options, each row
from the parameter's own help record (``get_help_record``: the flags, the value's type
and the help text with its default and valid range), the same text ``--help`` prints.

Written here rather than with mkdocs-click: typer >= 0.26 builds its commands on its own
fork of click, so mkdocs-click's ``isinstance(param, click.Option)`` drops every option
and the page showed none. The parameters' help records are the API both share.
"""

from __future__ import annotations

import html

MARKER = "<!-- segslip-cli-reference -->"
PROG = "segslip"


def _cell(text: str) -> str:
    """A markdown table cell: one line, HTML characters kept literal, a pipe as its entity
    (a literal one would end the cell)."""
    return html.escape(" ".join(text.split()), quote=False).replace("|", "&#124;")


def _description(command) -> str:
    """The command's help text as paragraphs (click's ``\\b`` no-rewrap marks dropped)."""
    text = (command.help or command.short_help or "").replace("\b", "")
    return "\n\n".join(" ".join(block.split()) for block in text.split("\n\n") if block.strip())


def _rows(command, ctx) -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
    """(arguments, options) of a command as (name, description) pairs, hidden ones left out."""
    arguments, options = [], []
    for param in command.get_params(ctx):
        if getattr(param, "hidden", False):
            continue
        if param.param_type_name == "argument":
            help_text = getattr(param, "help", None) or ""
            required = "required" if param.required else "optional"
            arguments.append((param.metavar or param.name.upper(), f"{help_text} ({required})".strip()))
            continue
        record = param.get_help_record(ctx)
        if record is not None:
            options.append(record)
    return arguments, options


def _table(title: str, rows: list[tuple[str, str]]) -> list[str]:
    if not rows:
        return []
    lines = ["", f"**{title}**", "", "| Name | Description |", "| --- | --- |"]
    lines += [f"| <code>{_cell(name)}</code> | {_cell(text)} |" for name, text in rows]
    return lines


def command_sections(command, ctx, path: str, depth: int) -> list[str]:
    """The markdown of one command and, for a group, of each of its commands."""
    lines = ["", f"{'#' * depth} {path}", ""]
    description = _description(command)
    if description:
        lines += [description, ""]
    usage = " ".join(command.collect_usage_pieces(ctx))
    lines += ["```text", f"Usage: {path} {usage}".rstrip(), "```"]
    arguments, options = _rows(command, ctx)
    lines += _table("Arguments", arguments)
    lines += _table("Options", options)
    if hasattr(command, "list_commands"):
        for name in command.list_commands(ctx):
            sub = command.get_command(ctx, name)
            if sub is None or getattr(sub, "hidden", False):
                continue
            with sub.make_context(name, [], parent=ctx, resilient_parsing=True) as sub_ctx:
                lines += command_sections(sub, sub_ctx, f"{path} {name}", depth + 1)
    return lines


def cli_reference(app=None) -> str:
    """The whole reference: ``segslip`` and every command under it (of ``app``, a typer
    app: default the ``segslip`` app)."""
    import typer

    if app is None:
        from segslip.cli import app

    command = typer.main.get_command(app)
    with command.make_context(PROG, [], resilient_parsing=True) as ctx:
        return "\n".join(command_sections(command, ctx, PROG, 2)).strip() + "\n"


def on_page_markdown(markdown: str, page, **kwargs) -> str:
    if MARKER not in markdown:
        return markdown
    return markdown.replace(MARKER, cli_reference())
