"""The trade-off front's figure (``segslip.sweep.pareto_front``): every pair of objectives
in 2-D, and the first three in 3-D, with the admissible designs behind the front, the
recommended design (the performance index's best cell) and the straight leg of the same
stiffness and gait as a reference.

The front is passed as an object with the fields of ``segslip.sweep.Front`` (this layer
does not import the sweep's): ``objectives``, ``quantities``, ``better``, ``rows``,
``recommended``, ``straight``, ``units`` and ``grid``.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from ..model.files import written_whole
from ._style import PALETTE, new_figure, save, style

_FRONT, _REFINED, _BEST, _CLOUD = PALETTE[0], PALETTE[2], PALETTE[1], "#bdbdbd"


def _column(front, quantity: str, si: bool) -> str:
    return f"{quantity}_si" if si and f"{quantity}_si" in front.units else quantity


def _axis_label(front, quantity: str, si: bool) -> str:
    name = _column(front, quantity, si)
    unit = front.units.get(name, "")
    better = front.better[front.quantities.index(quantity)]
    text = quantity.replace("_", " ")
    return f"{text} [{unit}] ({better} is better)" if unit else f"{text} ({better} is better)"


def _values(front, rows, quantity: str, si: bool) -> np.ndarray:
    name = _column(front, quantity, si)
    return np.array([np.nan if row.get(name) is None else float(row[name]) for row in rows], dtype=float)


def _cloud(front, quantity: str, si: bool) -> np.ndarray:
    values = np.asarray(front.grid.get("admissible", {}).get(quantity, []), dtype=float)
    if si and f"{quantity}_si" in front.units and len(values):
        # the cloud is kept in model units; the rows give the SI factor exactly
        rows = [row for row in front.rows if row.get(quantity) not in (None, 0.0)]
        if rows:
            values = values * (float(rows[0][f"{quantity}_si"]) / float(rows[0][quantity]))
    return values


def _reference(ax, front, x: str, y: str, si: bool) -> None:
    """The straight leg: a point where both its values exist, else a line at the one it has."""
    straight = front.straight
    if not straight or "leg" not in straight:
        return
    vx, vy = straight.get(_column(front, x, si)), straight.get(_column(front, y, si))
    if vx is not None and vy is not None:
        ax.plot([vx], [vy], marker="D", color="black", linestyle="none", label="straight leg")
    elif vx is not None:
        ax.axvline(vx, color="black", linestyle="--", linewidth=1.0, label="straight leg")
    elif vy is not None:
        ax.axhline(vy, color="black", linestyle="--", linewidth=1.0, label="straight leg")


def plot_front(front, path, *, si: bool = True, title: str | None = None, dpi: int = 150) -> Path:
    """Draw the front (``front_figure``) to ``path`` (PNG, PDF or SVG by its suffix),
    written whole.

    Parameters
    ----------
    front : segslip.sweep.Front
    path : str or Path
    si : bool
        Axes in SI where the front has SI values (a robot).
    title : str, optional
        The figure's title (default: what it shows).
    dpi : int

    Returns
    -------
    Path
    """
    with style():
        fig = front_figure(front, si=si, title=title)
        with written_whole(path) as tmp:
            save(fig, tmp, dpi=dpi)
    return Path(path)


def front_figure(front, *, si: bool = True, title: str | None = None):
    """The front's figure (see the module): a ``matplotlib.figure.Figure``.

    Parameters
    ----------
    front : segslip.sweep.Front
    si : bool
        Axes in SI where the front has SI values.
    title : str, optional
        The title (default: what it shows).
    """
    quantities = list(front.quantities)
    pairs = list(itertools.combinations(quantities, 2))
    three = len(quantities) >= 3
    panels = len(pairs) + int(three)
    columns = min(panels, 2 if panels <= 4 else 3)
    lines = -(-panels // columns)
    grid_rows = [row for row in front.rows if row.get("source") == "grid"]
    refined_rows = [row for row in front.rows if row.get("source") == "refined"]
    with style():
        fig = new_figure((4.6 * columns, 3.8 * lines))
        for k, (x, y) in enumerate(pairs):
            ax = fig.add_subplot(lines, columns, k + 1)
            ax.scatter(_cloud(front, x, si), _cloud(front, y, si), s=6, color=_CLOUD, label="admissible designs",
                       rasterized=True)
            ax.scatter(_values(front, grid_rows, x, si), _values(front, grid_rows, y, si), s=14, color=_FRONT,
                       label=f"front ({len(grid_rows)} grid cells)")
            if refined_rows:
                ax.scatter(_values(front, refined_rows, x, si), _values(front, refined_rows, y, si), s=14,
                           marker="^", color=_REFINED, label=f"refined ({len(refined_rows)})")
            if front.recommended:
                ax.plot([front.recommended.get(_column(front, x, si))], [front.recommended.get(_column(front, y, si))],
                        marker="*", markersize=14, color=_BEST, linestyle="none", label="recommended (best PI)")
            _reference(ax, front, x, y, si)
            ax.set_xlabel(_axis_label(front, x, si))
            ax.set_ylabel(_axis_label(front, y, si))
            if k == 0:
                ax.legend(fontsize=7, loc="best")
        if three:
            ax = fig.add_subplot(lines, columns, len(pairs) + 1, projection="3d")
            x, y, z = quantities[:3]
            ax.scatter(_values(front, front.rows, x, si), _values(front, front.rows, y, si),
                       _values(front, front.rows, z, si), s=10, color=_FRONT)
            if front.recommended:
                ax.scatter([front.recommended.get(_column(front, x, si))], [front.recommended.get(_column(front, y, si))],
                           [front.recommended.get(_column(front, z, si))], s=90, marker="*", color=_BEST)
            for setter, name in ((ax.set_xlabel, x), (ax.set_ylabel, y), (ax.set_zlabel, z)):
                unit = front.units.get(_column(front, name, si), "")
                setter(name.replace("_", " ") + (f" [{unit}]" if unit else ""), fontsize=8)
            ax.set_title("the front in 3-D", fontsize=9)
        fig.suptitle(title or f"Trade-off front: {', '.join(front.objectives)}\n{len(front.rows)} designs no other "
                              "admissible design beats in all (blue), the other admissible designs (grey)", fontsize=10)
    return fig
