"""docs/extending-cli.md, followed: the page's own command module and ``LIMITS`` row,
registered as the page says (``COMMAND_MODULES``), give what the page promises.

Independent routes: the click command tree through typer's CliRunner (what a user's
shell gets: the listing, the help, exit codes and output), the library's own stride for
the numbers, the docs hook's generated CLI reference, and the README's text.
"""

from __future__ import annotations

import importlib.util
import json
import re
import sys
import textwrap
import types
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from segslip.cli import _app, app
from segslip.cli._options import LIMITS, Limit

ROOT = Path(__file__).resolve().parents[2]
PAGE = (ROOT / "docs" / "extending-cli.md").read_text()
runner = CliRunner()


def _python_blocks(text: str) -> list[str]:
    """The page's python blocks, each as code (a block inside a list item is indented)."""
    return [textwrap.dedent(body) for _, body in
            re.findall(r"^( *)```python\n(.*?)^\1```", text, flags=re.M | re.S)]


@pytest.fixture
def hop_app(monkeypatch):
    """The app with the page's ``segslip hop``: its LIMITS row (step 3), its module
    (step 1) and its place in COMMAND_MODULES (step 2)."""
    module_code, limit_code = _python_blocks(PAGE)
    limit = eval(limit_code.strip().rstrip(","), {"Limit": Limit})
    monkeypatch.setitem(LIMITS, limit.name, limit)
    module = types.ModuleType("segslip.cli._hop")
    module.__package__ = "segslip.cli"
    monkeypatch.setitem(sys.modules, module.__name__, module)
    exec(compile(module_code, "docs/extending-cli.md", "exec"), module.__dict__)
    monkeypatch.setattr(_app, "COMMAND_MODULES", (*_app.COMMAND_MODULES, module))
    return _app.build_app()


def _flat(text: str) -> str:
    return " ".join(text.split())


def test_the_command_is_listed_and_its_help_shows_the_options_ranges(hop_app):
    listing = runner.invoke(hop_app, ["--help"])
    assert listing.exit_code == 0
    assert re.search(r"^\s*hop\s+Strides from an apex state", listing.output, flags=re.M), listing.output
    shown = runner.invoke(hop_app, ["hop", "--help"])
    assert shown.exit_code == 0, shown.output
    help_text = _flat(shown.output)
    assert "--hops INTEGER Strides to run, each from the apex the one before reached. Valid: [1, 100]. " \
           "Default: 1." in help_text, help_text
    assert "--height FLOAT" in help_text and "--json" in help_text
    assert "Parameters" not in help_text  # the docstring after the form feed is the API's


def test_the_command_computes_the_librarys_strides(hop_app):
    from segslip.model import build_ground, build_leg
    from segslip.stride_map import stride

    result = runner.invoke(hop_app, ["hop", "--hops", "2", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    first = stride(build_leg(), 1.05, 1.6, 25.0, build_ground())
    second = stride(build_leg(), first.apex_height, first.apex_speed, 25.0, build_ground())
    assert first.ok and second.ok
    assert data == {"status_1": "ok", "apex_height_1": first.apex_height, "apex_speed_1": first.apex_speed,
                    "status_2": "ok", "apex_height_2": second.apex_height, "apex_speed_2": second.apex_speed}


@pytest.mark.parametrize("arguments, line", [
    (["--hops", "0"], "segslip: error: --hops must be in [1, 100], got 0"),
    (["--hops", "1000"], "segslip: error: --hops must be in [1, 100], got 1000 (the command line's limit)"),
    (["--hops", "1.5"], "segslip: error: --hops must be a whole number, got 1.5"),
    (["--zeta", "-0.1"], "segslip: error: --zeta: damping_ratio must be >= 0, got -0.1 (valid range: [0, inf))"),
    (["--hops"], "Option '--hops' requires an argument."),  # typer's parse error, in segslip's one line
])
def test_bad_input_exits_2_with_one_line_naming_the_flag(hop_app, arguments, line):
    result = runner.invoke(hop_app, ["hop", *arguments], prog_name="segslip")
    assert result.exit_code == 2
    shown = result.output.strip()
    assert shown.count("\n") == 0 and shown.startswith("segslip") and shown.endswith(line), shown


def _cli_reference(command_app: typer.Typer) -> str:
    path = ROOT / "docs" / "_hooks" / "cli_reference.py"
    spec = importlib.util.spec_from_file_location("cli_reference_hook", path)
    hook = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(hook)
    return hook.cli_reference(command_app)


def test_the_cli_reference_has_the_commands_section(hop_app):
    reference = _cli_reference(hop_app)
    section = reference.split("### segslip hop\n", 1)[1].split("\n### ", 1)[0]
    assert section.startswith("\nStrides from an apex state")
    assert "```text\nUsage: segslip hop [OPTIONS]\n```" in section
    row = next(line for line in section.splitlines() if line.startswith("| <code>--hops INTEGER</code> |"))
    assert "Valid: [1, 100]. Default: 1." in row
    assert "### segslip hop" not in _cli_reference(app)  # the real app is left as it was


def _missing_from_readme(command_app: typer.Typer) -> list[str]:
    readme = (ROOT / "README.md").read_text()
    names = typer.main.get_command(command_app).commands
    return [name for name in names if not re.search(rf"`segslip {re.escape(name)}\b", readme)]


def test_every_command_has_a_row_in_the_readme(hop_app):
    """Step 4: the README's command table names every command; the page's new one is
    named as missing until its row is written."""
    assert _missing_from_readme(app) == []
    assert _missing_from_readme(hop_app) == ["hop"]
