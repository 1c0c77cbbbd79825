"""The package's shape: no import circle, and no module reaching into another
subpackage's private names.

Independent route: the import graph is built by grimp (the library import-linter runs
on) and by this file's own reading of every module's syntax tree, not by anything in
segslip. The layer order itself is import-linter's contract in ``pyproject.toml`` (CI
runs ``lint-imports``); these tests add what a layers contract cannot say.
"""

from __future__ import annotations

import ast
import pathlib
import sys

import grimp
import pytest

import segslip

PACKAGE_DIR = pathlib.Path(segslip.__file__).parent
#: root-level private modules every layer may read (the version string)
SHARED_PRIVATE = {"segslip._version"}


def _strongly_connected(graph) -> list[list[str]]:
    """Tarjan's algorithm over the module graph: components with more than one module
    are import circles."""
    sys.setrecursionlimit(max(10_000, sys.getrecursionlimit()))
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    circles: list[list[str]] = []

    def visit(module: str) -> None:
        index[module] = low[module] = len(index)
        stack.append(module)
        on_stack.add(module)
        for imported in graph.find_modules_directly_imported_by(module):
            if imported not in index:
                visit(imported)
                low[module] = min(low[module], low[imported])
            elif imported in on_stack:
                low[module] = min(low[module], index[imported])
        if low[module] == index[module]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == module:
                    break
            if len(component) > 1:
                circles.append(sorted(component))

    for module in sorted(graph.modules):
        if module not in index:
            visit(module)
    return circles


def test_no_import_circle_counting_function_local_imports():
    """grimp records every import statement, including those inside functions
    (``is_lazy``), so a circle hidden behind a local import is found too."""
    graph = grimp.build_graph("segslip", include_external_packages=False)
    assert _strongly_connected(graph) == []


def _module_name(path: pathlib.Path) -> str:
    parts = path.relative_to(PACKAGE_DIR.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _absolute(importer: str, is_package: bool, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    base = importer.split(".") if is_package else importer.split(".")[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _subpackage(module: str) -> str:
    parts = module.split(".")
    return ".".join(parts[:2]) if len(parts) > 1 else module


def _private_reaches() -> list[str]:
    found = []
    for path in sorted(PACKAGE_DIR.rglob("*.py")):
        importer = _module_name(path)
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            if not isinstance(node, ast.ImportFrom):
                continue
            source = _absolute(importer, path.name == "__init__.py", node)
            if not source.startswith("segslip") or _subpackage(source) == _subpackage(importer):
                continue
            if source in SHARED_PRIVATE:
                continue
            # inside another subpackage, every module below it and every name must be public
            inner = source.split(".")[2:]
            names = [alias.name for alias in node.names]
            targets = [f"{source}.{name}" for name in names]
            private_path = any(part.startswith("_") for part in inner)
            private_name = any(name.startswith("_") and f"{source}.{name}" not in SHARED_PRIVATE
                               for name in names if source != "segslip")
            if private_path or private_name:
                found.append(f"{importer} line {node.lineno}: from {source} import {', '.join(names)}"
                             f" ({', '.join(targets)})")
    return found


def test_no_module_takes_another_subpackages_underscored_names():
    """Each subpackage's public surface is its ``__init__``'s re-exports (or, for the
    private compiled core, its un-underscored modules); a module in another subpackage
    importing ``_name`` or ``pkg._module`` is reaching past that surface."""
    assert _private_reaches() == []


@pytest.mark.parametrize("module", ["segslip", "segslip.model.options"])
def test_light_modules_load_no_numerics(module):
    """``import segslip`` and the option declarations the CLI's ``--help`` reads load
    neither numba nor scipy (checked in a fresh interpreter)."""
    import subprocess

    code = (f"import sys, {module}; heavy = [m for m in ('numba', 'scipy', 'xarray', 'zarr') "
            "if m in sys.modules]; print(heavy)")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]"


#: import name -> its distribution, where the two differ
_DISTRIBUTIONS = {"PIL": "pillow", "tomli_w": "tomli-w", "lazy_loader": "lazy-loader", "distributed": "dask"}


def test_every_third_party_import_is_a_declared_dependency():
    """Route: each module's syntax tree (every ``import``, at any depth) against the
    ``dependencies`` of ``pyproject.toml`` and its optional extras of one feature each
    (``mujoco``; not ``test``, which the package never imports), read with tomllib; the
    standard library by ``sys.stdlib_module_names``."""
    import re
    import tomllib

    project = tomllib.loads((PACKAGE_DIR.parents[1] / "pyproject.toml").read_text())["project"]
    extras = [d for name, group in project.get("optional-dependencies", {}).items() if name != "test" for d in group]
    declared = {re.split(r"[<>=!~\[ ;]", d, maxsplit=1)[0].lower() for d in [*project["dependencies"], *extras]}
    missing = set()
    for path in PACKAGE_DIR.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                top = name.split(".")[0]
                if top == "segslip" or top in sys.stdlib_module_names or top == "__future__":
                    continue
                if _DISTRIBUTIONS.get(top, top).lower() not in declared:
                    missing.add(f"{top} ({path.relative_to(PACKAGE_DIR)})")
    assert sorted(missing) == []
