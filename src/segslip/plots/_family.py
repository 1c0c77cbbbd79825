"""Bifurcation diagrams of gait families, read exactly as ``segslip family`` writes them
(docs/model.md "Return map and fixed points", "Stability").

A family is a ``segslip.gaits.GaitTable`` with the columns ``FAMILY_COLUMNS``: the
varied parameter is named in ``parameter`` and its value is ``value``; folds and period
doublings are the rows whose ``point`` is ``"fold"`` or ``"period_doubling"`` (the
continuation locates them); ``stable`` is |eigenvalue| < 1. Nothing is guessed.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from ..gaits import FAMILY_COLUMNS, GaitTable
from ..model import LEGS
from ._style import PALETTE, STABLE_COLOR, UNSTABLE_COLOR, flatten_axes, label, new_figure, style

#: the marked point kinds of a family's ``point`` column
MARKED_POINTS = ("fold", "period_doubling")
_TEXT_COLUMNS = ("point", "parameter")
_INT_COLUMNS = ("branch",)
_BOOL_COLUMNS = ("stable",)


def _family_columns() -> tuple[str, ...]:

    return tuple(FAMILY_COLUMNS)


def _csv_value(column: str, text: str):
    """A CSV cell back to the type ``GaitTable.to_csv`` wrote (empty cell = None)."""
    if text == "":
        return None
    if column in _TEXT_COLUMNS:
        return text
    if column in _INT_COLUMNS:
        return int(text)
    if column in _BOOL_COLUMNS:
        if text not in ("True", "False"):
            raise ValueError(f"column {column!r} holds {text!r}, not True or False")
        return text == "True"
    return float(text)


def read_family(path):
    """A family written by ``segslip family`` (``GaitTable.to_csv`` or ``to_json``).

    Parameters
    ----------
    path : str or Path
        A ``.csv`` file with exactly the header ``FAMILY_COLUMNS``, or a ``.json`` file
        holding ``{"columns", "rows", "meta"}`` with those columns.

    Returns
    -------
    segslip.gaits.GaitTable
        The rows with their types restored (the JSON's ``meta`` too; a CSV has none).

    Raises
    ------
    ValueError
        For any other suffix, a header that is not segslip's family columns, or a cell
        that does not parse.

    Examples
    --------
    >>> import segslip, tempfile, pathlib
    >>> from segslip.gaits import family
    >>> table = family(segslip.StraightLeg(20.0), "touchdown_angle", 20.0, 21.0, energy=2.33)
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "family.json"
    >>> table.to_json(path)
    >>> read_family(path).rows == table.rows
    True
    """

    path = Path(path)
    columns = _family_columns()
    suffix = path.suffix.lower()
    if suffix == ".json":
        try:
            data = json.loads(path.read_text())
        except json.JSONDecodeError as error:
            raise ValueError(f"{path}: not valid JSON ({error})") from None
        if not isinstance(data, dict) or set(data) != {"columns", "rows", "meta"}:
            raise ValueError(f"{path}: not a segslip family (expected the object {{columns, rows, meta}} that "
                             "segslip family --output FILE.json writes)")
        if tuple(data["columns"]) != columns:
            raise ValueError(f"{path}: columns {data['columns']} are not segslip's family columns {list(columns)}")
        rows = data["rows"]
        if not isinstance(rows, list) or not all(isinstance(r, dict) and set(r) == set(columns) for r in rows):
            raise ValueError(f"{path}: every row must be an object with exactly the family columns")
        return GaitTable(columns, tuple(rows), dict(data["meta"] or {}))
    if suffix == ".csv":
        with path.open(newline="") as handle:
            reader = csv.reader(handle)
            header = next(reader, None)
            if header is None or tuple(header) != columns:
                raise ValueError(f"{path}: header {header} is not segslip's family columns {list(columns)}")
            rows = []
            for number, cells in enumerate(reader, start=2):
                if len(cells) != len(columns):
                    raise ValueError(f"{path}, line {number}: {len(cells)} cells for {len(columns)} columns")
                try:
                    rows.append({c: _csv_value(c, t) for c, t in zip(columns, cells)})
                except ValueError as error:
                    raise ValueError(f"{path}, line {number}: {error}") from None
        return GaitTable(columns, tuple(rows), {})
    raise ValueError(f"{path}: a family file must end in .csv or .json, got {path.suffix or 'no suffix'!r}")


def _rows_and_meta(family) -> tuple[list[dict], dict]:
    if hasattr(family, "rows") and hasattr(family, "meta"):
        return [dict(r) for r in family.rows], dict(family.meta)
    return [dict(r) for r in family], {}


def _number(value) -> float:
    return math.nan if value is None else float(value)


def family_markers(rows: Sequence[Mapping]) -> dict[str, list[int]]:
    """Row indices of the folds and period doublings a family located.

    Parameters
    ----------
    rows : sequence of mapping
        Family rows (``FAMILY_COLUMNS``).

    Returns
    -------
    dict
        ``{"fold": [...], "period_doubling": [...]}``: the rows whose ``point`` says so.
    """
    return {kind: [i for i, row in enumerate(rows) if row.get("point") == kind] for kind in MARKED_POINTS}


def family_stability(rows: Sequence[Mapping]) -> np.ndarray:
    """Per row, the family's ``stable`` flag (|eigenvalue| < 1; None counts as unstable).

    Parameters
    ----------
    rows : sequence of mapping
        Family rows (``FAMILY_COLUMNS``).

    Returns
    -------
    numpy.ndarray of bool
    """
    return np.array([bool(row.get("stable")) for row in rows], dtype=bool)


def _runs(flags: np.ndarray, valid: np.ndarray) -> list[tuple[bool, np.ndarray]]:
    """Consecutive runs of equal stability over valid rows; neighbouring runs share
    their boundary row so the branch is drawn without gaps."""
    runs: list[tuple[bool | None, list[int]]] = []
    for i in range(len(flags)):
        if not valid[i]:
            runs.append((None, []))
            continue
        if runs and runs[-1][0] == flags[i] and runs[-1][1]:
            runs[-1][1].append(i)
        elif runs and runs[-1][1] and runs[-1][0] is not None:
            runs.append((bool(flags[i]), [runs[-1][1][-1], i]))
        else:
            runs.append((bool(flags[i]), [i]))
    return [(bool(flag), np.array(indices)) for flag, indices in runs if flag is not None and indices]


def _leg_text(leg: Mapping) -> str:
    """A leg record (``Leg.to_dict()``) in words."""
    kind = str(leg.get("kind", "?"))
    text = f"{kind.replace('-', ' ')} leg, r = {leg.get('stiffness', math.nan):g}"
    if getattr(LEGS.get(kind), "segmented", True):  # a record of an unknown kind: show what there is
        text += f", lambda = {leg.get('segment_ratio', math.nan):g}, phi0 = {leg.get('knee_angle', math.nan):g} deg"
    if "attachment" in leg:
        text += f", p1, p2 = {leg['attachment'][0]:g}, {leg['attachment'][1]:g}"
    if leg.get("damping_ratio") is not None:
        text += f", zeta = {leg['damping_ratio']:g}"
    return text


def family_title(rows: Sequence[Mapping], meta: Mapping) -> str:
    """The default title of a family plot: the leg and the energy (or what is held fixed).

    Parameters
    ----------
    rows : sequence of mapping
        Family rows.
    meta : mapping
        The family's ``meta`` (empty for a CSV, which does not record the leg).

    Returns
    -------
    str
    """
    leg = _leg_text(meta["leg"]) if meta.get("leg") else "leg not recorded (a CSV family; the JSON records it)"
    energies = np.array([_number(r.get("energy")) for r in rows])
    energies = energies[np.isfinite(energies)]
    given = dict(meta.get("given") or {})
    if "energy" in given:
        energy = f"energy E = {given['energy']:.4g} m g l0"
    elif energies.size and np.ptp(energies) <= 1e-9 * max(1.0, abs(energies[0])):
        energy = f"energy E = {energies[0]:.4g} m g l0"
    elif energies.size:
        energy = f"energy E from {energies.min():.4g} to {energies.max():.4g} m g l0"
    else:
        energy = "energy not recorded"
    held = ", ".join(f"{k} = {v:g}" for k, v in given.items() if k != "energy")
    return f"{leg}; {energy}" + (f"; {held}" if held else "")


def _varied_label(rows: Sequence[Mapping], column: str) -> str:
    if column != "value":
        return label(column)
    name = rows[0].get("parameter") or "value"
    return label("touchdown_angle_deg" if name == "touchdown_angle" else name)


def _draw_branches(ax, rows, xs, ys) -> None:
    stable = family_stability(rows)
    valid = np.isfinite(xs) & np.isfinite(ys)
    seen = {True: False, False: False}
    branches = [r.get("branch") for r in rows]
    runs = []
    for branch in dict.fromkeys(branches):  # branches in order of appearance, drawn apart
        on_branch = np.array([b == branch for b in branches])
        runs += _runs(stable, valid & on_branch)
    for k, (flag, indices) in enumerate(runs):
        name = "stable" if flag else "unstable"
        (line,) = ax.plot(xs[indices], ys[indices], color=STABLE_COLOR if flag else UNSTABLE_COLOR,
                          ls="-" if flag else "--", lw=1.8 if flag else 1.4, label=None if seen[flag] else name)
        seen[flag] = True
        line.set_gid(f"branch:{name}:{k}")
    markers = family_markers(rows)
    for kind, marker_style in (("fold", dict(marker="s", color="black", label="fold")),
                               ("period_doubling", dict(marker="D", color=PALETTE[4], label="period doubling"))):
        indices = [i for i in markers[kind] if valid[i]]
        if indices:
            (points,) = ax.plot(xs[indices], ys[indices], ls="none", ms=6, mec="white", mew=0.8, zorder=5,
                                **marker_style)
            points.set_gid(kind)


def _draw_eigenvalues(ax, xs, eigen, x_label: str) -> None:
    from matplotlib.ticker import FuncFormatter, SymmetricalLogLocator

    ax.axhspan(-1.0, 1.0, color="0.93", lw=0, zorder=0)
    for level in (-1.0, 1.0):
        ax.axhline(level, color="0.5", lw=0.7, ls=":")
    (line,) = ax.plot(xs, eigen, color=PALETTE[2], marker=".", ms=3, lw=0.8)
    line.set_gid("eigenvalue")
    finite = eigen[np.isfinite(eigen)]
    if finite.size and np.max(np.abs(finite)) > 10.0:
        # eigenvalues blow up near singular gaits: linear inside |eig| <= 1, log outside;
        # ticks as plain numbers (-10, -1, 0, 1, 10), never "-10^0"
        ax.set_yscale("symlog", linthresh=1.0)
        ax.yaxis.set_major_locator(SymmetricalLogLocator(base=10.0, linthresh=1.0))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    ax.set_xlabel(x_label)
    ax.set_ylabel("eigenvalue (real part) [-]")
    ax.set_title("|eig| < 1: self-stable (shaded)", fontsize=8)


def plot_family(family, *, parameter: str | None = None, y: str = "apex_height", eigenvalues: bool = True,
                axes=None, title: str | None = None):
    """Bifurcation diagram of a family of fixed points (docs/model.md "Return map").

    Stable branches are solid blue, unstable dashed vermillion; folds are black squares,
    period doublings orange diamonds (the family's ``point`` column). With
    ``eigenvalues`` a second panel shows the eigenvalue against the parameter, with the
    band |eig| < 1 shaded (symlog with plain-number ticks when it grows past 10).

    Parameters
    ----------
    family : GaitTable or sequence of mapping
        ``segslip.gaits.family(...)``, ``read_family(path)``, or its ``to_rows()``.
    parameter : str, optional
        Column along x; default ``value`` (the varied parameter the ``parameter``
        column names).
    y : str
        Column along y in the main panel.
    eigenvalues : bool
        Add the eigenvalue panel.
    axes : Axes or sequence of Axes, optional
        One (main panel) or two (main, eigenvalue) to draw into.
    title : str, optional
        Default: the leg and the energy (``family_title``).

    Returns
    -------
    matplotlib.figure.Figure
        Line gids ``branch:stable:<k>``, ``branch:unstable:<k>``, ``fold``,
        ``period_doubling``, ``eigenvalue``.
    """
    rows, meta = _rows_and_meta(family)
    if not rows:
        raise ValueError("the family has no rows")
    column = "value" if parameter is None else parameter
    for name, what in ((column, "parameter"), (y, "y")):
        if name not in rows[0]:
            raise ValueError(f"{what} {name!r} is not a column of the family (columns: {list(rows[0])})")
    xs = np.array([_number(r.get(column)) for r in rows])
    ys = np.array([_number(r.get(y)) for r in rows])
    x_label = _varied_label(rows, column)
    with style():
        if axes is None:
            fig = new_figure((7.0, 3.2) if eigenvalues else (4.0, 3.2))
            main_ax, eig_ax = fig.subplots(1, 2) if eigenvalues else (fig.subplots(1, 1), None)
        else:
            flat = flatten_axes(axes, (1, 2), "plot_family")
            main_ax, eig_ax = flat[0], (flat[1] if len(flat) > 1 and eigenvalues else None)
            fig = main_ax.figure
        _draw_branches(main_ax, rows, xs, ys)
        main_ax.set_xlabel(x_label)
        main_ax.set_ylabel(label(y))
        main_ax.legend(frameon=False)
        if eig_ax is not None:
            _draw_eigenvalues(eig_ax, xs, np.array([_number(r.get("eigenvalue")) for r in rows]), x_label)
        text = family_title(rows, meta) if title is None else title
        if axes is None:
            fig.suptitle(text, fontsize=9)
        else:  # someone else's figure: title the panel, not their figure
            main_ax.set_title(text, fontsize=8)
    return fig
