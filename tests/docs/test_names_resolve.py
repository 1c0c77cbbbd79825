"""Every name of segslip that the sources' docstrings and comments, the docs pages and the
README mention still exists, so a rename or a move cannot leave a stale pointer behind.

Independent route: the text, read with regular expressions, and Python's import system.
Two kinds of names are checked:

* dotted names that start with ``segslip.`` (``segslip.cost.passive_check``): the longest
  prefix that imports, then attributes;
* names in double backticks inside ``src`` that start with one of segslip's own modules or
  packages (``_core.stance``, ``fixedpoint._scan``, ``stride_map.core_parameters``), which a
  docstring writes relative to the package: each must resolve under some package of
  segslip.

An entry-point group declared in pyproject.toml (``segslip.commands``) is a name too, a
file name (``jit.py``) must be a file of the package, and a class's name in lower case
stands for an instance of it (``ground.storage``: ``segslip.Ground.storage``). A private
name alone in double backticks (``_p``) must be defined somewhere in the sources.
"""

import importlib
import re
import tomllib
from pathlib import Path


ROOT = Path(__file__).resolve().parents[2]
SOURCES = sorted((ROOT / "src" / "segslip").rglob("*.py"))
PAGES = sorted((ROOT / "docs").rglob("*.md")) + [ROOT / "README.md"]
ABSOLUTE = re.compile(r"(?<![\w/.-])segslip(?:\.[A-Za-z_]\w*)+")
BACKTICKED = re.compile(r"``([A-Za-z_]\w*(?:\.[A-Za-z_]\w*)+)(?:\(\))?``")
ENTRY_GROUPS = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["project"].get("entry-points", {}))
# from the file tree, not by importing every module (``segslip.__main__`` would run the CLI)
MODULES = sorted(".".join(path.relative_to(ROOT / "src").with_suffix("").parts).removesuffix(".__init__")
                 for path in SOURCES)
PACKAGES = [name for name in MODULES if (ROOT / "src" / name.replace(".", "/") / "__init__.py").exists()]
OWN = {name.rsplit(".", 1)[-1] for name in MODULES if name != "segslip"}  # each module's own name


def _resolves(name: str) -> bool:
    parts = name.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            found = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for attribute in parts[cut:]:
            if not hasattr(found, attribute):
                return False
            found = getattr(found, attribute)
        return True
    return False


def _relative_resolves(name: str) -> bool:
    if name.endswith(".py"):
        return any(path.name == name for path in SOURCES)
    head, _, rest = name.partition(".")
    if _resolves(f"segslip.{head.title().replace('_', '')}.{rest}"):  # an instance of a class
        return True
    return any(_resolves(f"{package}.{name}") for package in PACKAGES)


def _stale(names: dict[str, set[str]], resolves) -> dict[str, list[str]]:
    return {name: sorted(where) for name, where in sorted(names.items()) if not resolves(name)}


def test_every_segslip_name_in_the_docstrings_and_docs_exists():
    names: dict[str, set[str]] = {}
    for path in SOURCES + PAGES:
        for match in ABSOLUTE.finditer(path.read_text()):
            names.setdefault(match.group().rstrip("."), set()).add(str(path.relative_to(ROOT)))
    stale = _stale(names, lambda name: name in ENTRY_GROUPS or _resolves(name))
    assert not stale, f"names that no longer exist (rename them where they are written): {stale}"


def test_every_relative_module_name_in_the_docstrings_exists():
    names: dict[str, set[str]] = {}
    for path in SOURCES:
        for match in BACKTICKED.finditer(path.read_text()):
            if match.group(1).split(".")[0] in OWN:
                names.setdefault(match.group(1), set()).add(str(path.relative_to(ROOT)))
    assert len(names) > 20  # the pattern still finds the names the sources write
    stale = _stale(names, _relative_resolves)
    assert not stale, f"names that no longer exist (rename them where they are written): {stale}"


#: names of the store's file format, not of Python objects
FORMAT_NAMES = {"_segslip", "_FillValue"}


def test_every_private_name_in_the_docstrings_is_defined():
    text = "\n".join(path.read_text() for path in SOURCES)
    defined = set(re.findall(r"(?:def|class)\s+(\w+)", text)) | set(re.findall(r"(\w+)\s*[:=]", text)) | OWN
    names: dict[str, set[str]] = {}
    for path in SOURCES:
        for match in re.finditer(r"``(_[a-z]\w*)``", path.read_text()):
            names.setdefault(match.group(1), set()).add(str(path.relative_to(ROOT)))
    stale = _stale(names, lambda name: name in defined or name in FORMAT_NAMES)
    assert not stale, f"private names that no longer exist (rename them where they are written): {stale}"
