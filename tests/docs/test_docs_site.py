"""The documentation site: the strict build, every .md file the repository names, the
settings table of docs/model.md.

Independent routes: mkdocs itself (``--strict`` turns every broken link, missing nav
page and unresolved API reference into an error); ``git ls-files`` for what exists;
``segslip.model.options.SETTINGS`` (the one declaration of every setting) for the table.
"""

import math
import re
import subprocess
import sys
from pathlib import Path

import pytest
from _settings_table import settings_table

ROOT = Path(__file__).resolve().parents[2]


def _tracked_files() -> list[str]:
    result = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True)
    return [name for name in result.stdout.splitlines() if (ROOT / name).exists()]


FLAG = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]*")


def _segslip(*args: str) -> str:
    result = subprocess.run([sys.executable, "-m", "segslip", *args], cwd=ROOT, capture_output=True, text=True,
                            env={"PATH": "/usr/bin:/bin", "COLUMNS": "200", "TERM": "dumb"})
    assert result.returncode == 0, result.stderr[-2000:]
    return result.stdout


def _commands() -> list[str]:
    """The commands ``segslip --help`` lists."""
    listing = _segslip("--help").split("Commands", 1)[1]
    return re.findall(r"^[\s\u2502]*([a-z][a-z-]+)\s{2,}", listing, flags=re.M)


def _help_flags(command: str) -> set[str]:
    """Every --flag that ``segslip COMMAND --help`` prints."""
    return set(FLAG.findall(_segslip(command, "--help")))


def test_strict_build_succeeds(tmp_path):
    """mkdocs build --strict, into a temporary folder (never the repository)."""
    site = tmp_path / "site"
    result = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)],
                            cwd=ROOT, capture_output=True, text=True, env={"NO_MKDOCS_2_WARNING": "1",
                                                                           "PATH": "/usr/bin:/bin"})
    assert result.returncode == 0, result.stderr[-3000:]
    for page in ("index.html", "model/index.html", "validation/index.html", "tutorial/index.html",
                 "cli/index.html", "api/index.html", "gallery/index.html", "explore/index.html"):
        assert (site / page).is_file(), page
    # the CLI page is generated from the typer app: every command has a section, and every
    # option its --help lists (read from the command line itself, in a subprocess) is in it
    cli = (site / "cli" / "index.html").read_text()
    for command in _commands():
        assert f'id="segslip-{command}"' in cli, command
        section = cli.split(f'id="segslip-{command}"', 1)[1].split('<h3 id="segslip-', 1)[0]
        missing = [flag for flag in _help_flags(command) if f"{flag}" not in section]
        assert not missing, (command, missing)
    # the API page resolved the docstrings of the main entry points
    api = (site / "api" / "index.html").read_text()
    for name in ("segslip.model.legs.LinearKneeLeg", "segslip.gaits.fixed_point", "segslip.cost.cost_of",
                 "segslip.stride_map.stride"):
        assert f'id="{name}"' in api, name
    # the math is served with the site (no network needed to render it)
    assert (site / "javascripts" / "mathjax" / "tex-chtml.js").is_file()


MD_NAME = re.compile(r"[\w./-]*[\w-]\.md\b")
# names that are not files of this repository: written by segslip at run time into the
# user's output folder, or generic text
NOT_REPO_FILES = {"summary.md"}


def test_every_md_file_named_in_the_repository_exists():
    """Every ``*.md`` path any tracked text file names is a tracked file (relative to
    the naming file, to the repository root, or to docs/ where mkdocs.yml's names live)."""
    tracked = set(_tracked_files())
    missing = []
    for name in tracked:
        path = ROOT / name
        if path.suffix not in {".py", ".md", ".toml", ".yml", ".yaml", ".txt", ".cfg", ""} or "javascripts" in name:
            continue
        try:
            text = path.read_text()
        except (UnicodeDecodeError, IsADirectoryError):
            continue
        for mention in set(MD_NAME.findall(text)):
            base = mention.split("/")[-1]
            if base in NOT_REPO_FILES or mention.startswith("http"):
                continue
            candidates = {(path.parent / mention).resolve(), (ROOT / mention).resolve(),
                          (ROOT / "docs" / mention).resolve()}
            if not any(str(c.relative_to(ROOT)) in tracked for c in candidates if c.is_relative_to(ROOT)):
                missing.append(f"{name}: {mention}")
    assert not missing, missing


def test_no_file_names_the_owners_specification():
    """The repository's model page is docs/model.md; nothing points elsewhere."""
    owners_name = "MODEL" + ".md"  # spelled in two parts so this file does not name it
    offenders = [name for name in _tracked_files()
                 if (ROOT / name).suffix in {".py", ".md", ".toml", ".yml"} and owners_name in (ROOT / name).read_text()]
    assert not offenders, offenders


def test_model_page_settings_table_matches_the_declaration():
    """docs/model.md's table of settings is the one SETTINGS renders (name, flag,
    default, unit, range, legs, meaning), so no default on the page can drift."""
    page = (ROOT / "docs" / "model.md").read_text()
    block = page.split("<!-- settings-table:", 1)[1].split("-->", 1)[1].split("<!-- end settings-table -->")[0]
    assert block.strip() == settings_table().strip(), (
        "regenerate with: .venv/bin/python tests/docs/_settings_table.py")


@pytest.mark.parametrize("heading", ["Units", "Bodies and phases", "Legs", "Dampers", "Ground",
                                     "Return map and fixed points", "Stability", "Losses and cost of locomotion",
                                     "Mobility and performance index", "The paper's headline, as a target",
                                     "What an independent check found"])
def test_model_page_has_the_cited_sections(heading):
    """The code and its help texts cite docs/model.md by these section names."""
    page = (ROOT / "docs" / "model.md").read_text()
    assert f"\n## {heading}\n" in page


def test_model_page_quotes_the_solver_constants():
    """docs/model.md's integration and root tolerances are the code's."""
    from segslip._core import fixedpoint as fpc
    from segslip._core import stance as st
    from segslip.stride_map import DEFAULT_TOLERANCES

    page = " ".join((ROOT / "docs" / "model.md").read_text().split())
    t = DEFAULT_TOLERANCES

    def sci(value: float) -> str:
        return f"{value:g}".replace("e-0", "e-")  # 1e-09 is written 1e-9

    for text in (f"`rtol = {sci(t.rtol)}`", f"`atol = {sci(t.atol)}`", f"`loss_rtol = {sci(t.loss_rtol)}`",
                 f"`loss_atol = {sci(t.loss_atol)}`", f"({st.MAX_STANCE_TIME:g} time units by default)"):
        assert text in page, text
    exponent = round(math.log10(fpc.SPEED_MISMATCH_TOL)), round(math.log10(fpc.RESIDUAL_TOL))
    assert f"\\le 10^{{{exponent[0]}}}" in page and f"\\le 10^{{{exponent[1]}}}" in page
