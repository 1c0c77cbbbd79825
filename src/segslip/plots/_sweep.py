"""Maps of sweep variables over two axes (docs/model.md "Mobility and performance
index"; the paper's Fig. 2): failed cells in their own grey with their reasons, log
axes drawn as log axes, nearly flat fields labelled with their spread, and the best
cell starred only when it is one cell (several cells equal to rounding are "ties")."""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ..model import Status
from ._style import FAILURE_COLOR, label, new_figure, style

#: variables whose best value is the largest one (all others: the smallest)
#: larger is better: the star marks the largest (mobility, the stable window, the robustness outputs)
MAXIMISED = ("mobility", "stable_window_deg", "max_step_down", "max_step_up", "viability_measure", "viable_fraction",
             "max_step_down_m", "max_step_up_m")
#: cells within this fraction of the field's largest magnitude of the best value tie
#: (the p1 = p2 diagonal ties to ~1e-14; distinct designs differ by far more than 1e-9)
TIE_RELATIVE = 1e-9
#: a field whose (max - min) / max|value| is below this is "nearly flat": it is labelled
#: with its spread and its colours span at least FLAT_COLOUR_SPAN of |value|, so a 2 %
#: spread is not painted across the whole colour map
FLAT_SPREAD = 0.05
FLAT_COLOUR_SPAN = 0.10
#: a field whose relative spread is below this spans a narrow range: its colour bar says
#: so ("spread 8.9 %"), since the colours stretch that range over the whole map
NARROW_SPREAD = 0.25
#: colours are clipped to these percentiles of the finite values (each a cell's own
#: value: numpy's "nearest" method) when the full range is more than CLIP_WHEN times
#: their range (a few outlier cells, e.g. next to a no-gait band, would otherwise paint
#: the interior one flat colour); the bar says so
ROBUST_PERCENTILES = (2.0, 98.0)
CLIP_WHEN = 2.0


def _ok_code() -> int:

    return Status.OK.code


def _check_at(dataset, variable: str, at: Mapping[str, Any]) -> None:
    for name, value in at.items():
        if name not in dataset[variable].dims:
            raise ValueError(f"--at {name}: not an axis of {variable} (axes: {list(dataset[variable].dims)})")
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"--at {name}={value!r}: the value must be a number") from None
        if not np.isfinite(number):
            raise ValueError(f"--at {name}={value!r}: the value must be finite")


def sweep_slice(dataset, variable: str, *, x: str | None = None, y: str | None = None,
                at: Mapping[str, Any] | None = None):
    """The 2-D slice of ``dataset[variable]`` over axes (x, y), other axes fixed by
    ``at`` (nearest grid value).

    Parameters
    ----------
    dataset : xarray.Dataset
        A sweep (one variable per output, coordinates = axes, optional int ``status``).
    variable : str
        The variable to slice.
    x, y : str, optional
        The two free axes (default: the first free axes in order).
    at : mapping, optional
        Other axes' values (nearest grid value is taken).

    Returns
    -------
    tuple
        (values DataArray with dims (y, x), failed boolean DataArray with dims (y, x),
        x name, y name).
    """
    if variable not in dataset.data_vars:
        raise ValueError(f"variable {variable!r} is not in the store (variables: {sorted(dataset.data_vars)})")
    at = dict(at or {})
    _check_at(dataset, variable, at)
    data = dataset[variable]
    if at:
        data = data.sel({k: v for k, v in at.items()}, method="nearest")
    free = [d for d in data.dims if data.sizes[d] > 1 or d in (x, y)]
    if x is None or y is None:
        rest = [d for d in free if d not in (x, y)]
        if x is None:
            x = rest.pop(0) if rest else None
        if y is None:
            y = rest.pop(0) if rest else None
    if x is None or y is None or x == y:
        raise ValueError(f"need two different axes to map {variable} (free axes: {free})")
    for axis in (x, y):
        if axis not in data.dims:
            raise ValueError(f"axis {axis!r} is not an axis of {variable} (axes: {list(dataset[variable].dims)})")
    extra = [d for d in data.dims if d not in (x, y)]
    if any(data.sizes[d] > 1 for d in extra):
        raise ValueError(f"fix the other axes with --at name=value: {[d for d in extra if data.sizes[d] > 1]}")
    data = data.squeeze(extra, drop=False).transpose(y, x)
    failed = ~np.isfinite(data.astype(float))
    if "status" in dataset.data_vars and variable != "status":
        failed = failed | (_status_slice(dataset, data, at, x, y) != _ok_code())
    return data, failed, x, y


def _status_slice(dataset, data, at, x, y):
    status = dataset["status"]
    if at:
        status = status.sel({k: v for k, v in at.items() if k in status.dims}, method="nearest")
    status = status.squeeze([d for d in status.dims if d not in (x, y)], drop=False)
    return status.broadcast_like(data).transpose(y, x)


def axis_scale(dataset, name: str) -> str:
    """``"log"`` when the sweep axis was log-spaced (its ``scale`` attribute), else
    ``"linear"``."""
    attrs = dataset[name].attrs if name in dataset.coords else {}
    return "log" if attrs.get("scale") == "log" else "linear"


def cell_edges(centres: np.ndarray, scale: str) -> np.ndarray:
    """Edges of the cells around grid values: midpoints, geometric on a log axis (so
    every cell is drawn as wide as its neighbours on the axis it is drawn on).

    Examples
    --------
    >>> cell_edges(np.array([1.0, 2.0, 4.0]), "log").round(6).tolist()
    [0.707107, 1.414214, 2.828427, 5.656854]
    """
    values = np.log(centres) if scale == "log" else np.asarray(centres, dtype=float)
    if values.size == 1:
        edges = values[0] + np.array([-0.5, 0.5])
    else:
        middle = (values[1:] + values[:-1]) / 2.0
        edges = np.concatenate([[2 * values[0] - middle[0]], middle, [2 * values[-1] - middle[-1]]])
    return np.exp(edges) if scale == "log" else edges


def _set_scale(ax, which: str, scale: str, values: np.ndarray) -> None:
    """A log axis with plain-number ticks at 1, 1.6, 2.5, 4, 6 x 10^k (0.4, 0.6, 1, 1.6, 2.5)."""
    if scale != "log":
        return
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    axis = ax.xaxis if which == "x" else ax.yaxis
    (ax.set_xscale if which == "x" else ax.set_yscale)("log")
    axis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 1.6, 2.5, 4.0, 6.0)))
    axis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    axis.set_minor_formatter(NullFormatter())
    (ax.set_xlim if which == "x" else ax.set_ylim)(*cell_edges(values, "log")[[0, -1]])


def field_spread(values) -> dict | None:
    """Least and largest finite value and the relative spread (max - min)/max|value|;
    None for an empty field."""
    finite = np.asarray(values, dtype=float)
    finite = finite[np.isfinite(finite)]
    if not finite.size:
        return None
    low, high = float(finite.min()), float(finite.max())
    scale = max(abs(low), abs(high))
    return {"min": low, "max": high, "relative": (high - low) / scale if scale > 0 else 0.0}


def robust_range(values) -> dict | None:
    """The percentile range colours are clipped to (``ROBUST_PERCENTILES``) and the count
    of cells beyond it, when the full range exceeds ``CLIP_WHEN`` times it; else None."""
    finite = np.asarray(values, dtype=float)
    finite = finite[np.isfinite(finite)]
    if finite.size < 10:  # a percentile of a handful of cells is one of them: nothing to clip
        return None
    low, high = (float(v) for v in np.percentile(finite, ROBUST_PERCENTILES, method="nearest"))
    if not high > low or finite.max() - finite.min() <= CLIP_WHEN * (high - low):
        return None
    return {"low": low, "high": high, "below": int((finite < low).sum()), "above": int((finite > high).sum()),
            "percentiles": ROBUST_PERCENTILES}


def _colour_range(spread: dict | None, vmin, vmax, clipped: dict | None = None) -> tuple:
    if vmin is None and vmax is None and clipped is not None:
        return clipped["low"], clipped["high"]
    if vmin is not None or vmax is not None or spread is None or spread["relative"] >= FLAT_SPREAD:
        return vmin, vmax
    centre = (spread["min"] + spread["max"]) / 2.0
    half = max(spread["max"] - spread["min"], FLAT_COLOUR_SPAN * max(abs(spread["min"]), abs(spread["max"]))) / 2
    return (centre - half, centre + half) if half > 0 else (None, None)


def best_cells(masked: np.ma.MaskedArray, optimum: str) -> tuple[float, np.ndarray]:
    """The best value of the unmasked cells and the (row, col) of every cell that ties
    with it (within ``TIE_RELATIVE`` of the field's largest magnitude)."""
    best = float(masked.max() if optimum == "max" else masked.min())
    tolerance = TIE_RELATIVE * float(np.ma.abs(masked).max())
    tied = (~np.ma.getmaskarray(masked)) & (np.abs(masked.filled(np.nan) - best) <= tolerance)
    return best, np.argwhere(tied)


def _mark_optimum(ax, masked, optimum: str, xs, ys) -> list:
    best, cells = best_cells(masked, optimum)
    if len(cells) == 1:
        row, col = cells[0]
        (star,) = ax.plot([xs[col]], [ys[row]], marker="*", ms=13, color="black", mec="white", mew=1.0,
                          ls="none", zorder=6, label=f"{optimum} {best:.4g} at ({xs[col]:.3g}, {ys[row]:.3g})")
        star.set_gid("optimum")
        return [star]
    (dots,) = ax.plot(xs[cells[:, 1]], ys[cells[:, 0]], marker=".", ms=3, color="white", mec="black", mew=0.3,
                      alpha=0.8, ls="none", zorder=6, label=f"ties: {len(cells)} cells share the {optimum} "
                                                              f"{best:.4g} (no single best)")
    dots.set_gid("ties")
    return [dots]


def _draw_failures(ax, dataset, data, bad, x, y, at, x_edges, y_edges) -> list:
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    if not bad.any():
        return []
    failure = ax.pcolormesh(x_edges, y_edges, np.ma.masked_array(np.ones(bad.shape), mask=~bad),
                            cmap=ListedColormap([FAILURE_COLOR]), vmin=0, vmax=2)
    failure.set_gid("failures")
    reasons = failure_reasons(dataset, data, bad, x, y, at)
    return [Patch(color=FAILURE_COLOR, label=f"grey: no periodic gait in {int(bad.sum())} of {bad.size} cells"
                                             + (f" ({reasons})" if reasons else ""))]


def _draw_values(ax, kind, xs, ys, x_edges, y_edges, masked, cmap, vmin, vmax):
    if kind == "heatmap" or masked.count() < 4:
        mesh = ax.pcolormesh(x_edges, y_edges, masked, cmap=cmap, vmin=vmin, vmax=vmax)
    else:
        mesh = ax.contourf(xs, ys, masked, levels=12, cmap=cmap, vmin=vmin, vmax=vmax)
        lines = ax.contour(xs, ys, masked, levels=mesh.levels, colors="white", linewidths=0.4, alpha=0.6)
        lines.set_gid("contours")
    mesh.set_gid("values")
    return mesh


def colour_note(spread: dict | None, clipped: dict | None) -> str:
    """What the colour bar must say beside its label: a narrow range's spread, and the
    clipping of outliers (empty when neither applies)."""
    notes = []
    if spread is not None and spread["relative"] < NARROW_SPREAD:
        flat = "nearly flat: " if spread["relative"] < FLAT_SPREAD else ""
        # a positive field's spread as max/min - 1, the figure the study's summary quotes
        relative = spread["max"] / spread["min"] - 1.0 if spread["min"] > 0 else spread["relative"]
        notes.append(f"{flat}{spread['min']:.4g} to {spread['max']:.4g} (spread {100 * relative:.2g} %)")
    if clipped is not None:
        low, high = clipped["percentiles"]
        notes.append(f"clipped to the {low:g}-{high:g} percentile range [{clipped['low']:.4g}, {clipped['high']:.4g}]"
                     f": {clipped['below'] + clipped['above']} cells beyond")
    return "\n".join(notes)


def _colorbar(fig, ax, mesh, variable, dataset, spread, clipped) -> None:
    note = colour_note(spread, clipped)
    text = label(variable, dataset[variable].attrs) + (f"\n{note}" if note else "")
    extend = "neither" if clipped is None else {(True, True): "both", (True, False): "min",
                                                 (False, True): "max"}.get((clipped["below"] > 0,
                                                                            clipped["above"] > 0), "neither")
    colorbar = fig.colorbar(mesh, ax=ax, extend=extend)
    colorbar.set_label(text, fontsize=7 if note else None)


def _draw_stability(ax, dataset, xs, ys, x, y, at, x_edges, y_edges) -> list:
    """Hatch the cells whose design is not self-stable (|eigenvalue| >= 1) and draw the
    boundary |eigenvalue| = 1 between cell centres (gids ``unstable``,
    ``stable_boundary``), when the sweep holds the eigenvalue; a legend entry counts
    them."""
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    if "eigenvalue" not in dataset.data_vars:
        return []
    eig, failed, _, _ = sweep_slice(dataset, "eigenvalue", x=x, y=y, at=at)
    size = np.where(np.asarray(failed.values, dtype=bool), np.nan, np.abs(np.asarray(eig.values, dtype=float)))
    known = np.isfinite(size)
    if not known.any():
        return []
    unstable = known & (size >= 1.0)
    count = int(unstable.sum())
    if not count:
        return [Patch(facecolor="none", edgecolor="none", label=f"all {int(known.sum())} gaits self-stable")]
    hatched = ax.pcolor(x_edges, y_edges, np.ma.masked_array(np.ones(size.shape), mask=~unstable),
                        cmap=ListedColormap(["none"]), hatch="////", edgecolor="black", linewidth=0.0)
    hatched.set_gid("unstable")
    handles = [Patch(facecolor="none", edgecolor="black", hatch="////",
                     label=f"hatched: not self-stable, {count} of {int(known.sum())}")]
    if len(xs) > 1 and len(ys) > 1 and (~unstable & known).any():
        edge = ax.contour(xs, ys, np.where(known, size, np.nan), levels=[1.0], colors="black", linewidths=1.0,
                          linestyles="--")
        edge.set_gid("stable_boundary")
        handles.append(Line2D([], [], color="black", lw=1.0, ls="--", label="|eig| = 1"))
    return handles


def plot_sweep(dataset, variable: str, *, x: str | None = None, y: str | None = None,
               at: Mapping[str, Any] | None = None, kind: str = "heatmap", optimum: str | None = "auto",
               cmap: str = "viridis", ax=None, title: str | None = None, vmin: float | None = None,
               vmax: float | None = None, colorbar: bool = True, stability: bool = True):
    """Map of one variable of a sweep over two axes (docs/model.md "Mobility and
    performance index"; the paper's Fig. 2).

    Parameters
    ----------
    dataset : xarray.Dataset
        A sweep: one variable per output, coordinates = sweep axes (a coordinate whose
        ``scale`` attribute is ``"log"`` is drawn on a log axis), optional int ``status``.
    variable : str
        What to map.
    x, y : str, optional
        The axes along x and y (default: the first two free axes).
    at : mapping, optional
        Values of the other axes (nearest grid value).
    kind : {"heatmap", "contour"}
        Cell colours, or filled contours.
    optimum : {"auto", "min", "max", None}
        Mark the best cell (``auto``: max for ``MAXIMISED``, min otherwise) with a star (gid
        ``optimum``); when several cells tie to rounding they are dotted instead (gid
        ``ties``) and the legend says "ties".
    cmap : str
        Colour map.
    ax : Axes, optional
        Draw into this Axes.
    title : str, optional
        Default: the values of the fixed axes.
    vmin, vmax : float, optional
        Colour range (to share one scale between panels).
    colorbar : bool
        Draw this panel's colour bar.
    stability : bool
        With the sweep's ``eigenvalue``: hatch the designs that are not self-stable and
        draw the boundary |eigenvalue| = 1.

    Returns
    -------
    matplotlib.figure.Figure
        Failed cells (``status`` not ok, or a non-finite value) are drawn in their own
        grey (gid ``failures``), explained in the legend with their count and reasons.
        A narrow field's colour bar states its range and spread; colours clipped to a
        robust range (``robust_range``) say so on the bar, which is then extended.
    """
    if kind not in ("heatmap", "contour"):
        raise ValueError(f"kind must be 'heatmap' or 'contour', got {kind!r}")
    if optimum not in ("auto", "min", "max", None):
        raise ValueError(f"optimum must be 'auto', 'min', 'max' or None, got {optimum!r}")
    data, failed, x, y = sweep_slice(dataset, variable, x=x, y=y, at=at)
    bad = np.asarray(failed.values, dtype=bool)
    masked = np.ma.masked_array(np.asarray(data.values, dtype=float), mask=bad)
    xs, ys = (np.asarray(data[name].values, dtype=float) for name in (x, y))
    x_scale, y_scale = axis_scale(dataset, x), axis_scale(dataset, y)
    x_edges, y_edges = cell_edges(xs, x_scale), cell_edges(ys, y_scale)
    spread = field_spread(masked.compressed())
    clipped = robust_range(masked.compressed()) if vmin is None and vmax is None else None
    vmin, vmax = _colour_range(spread, vmin, vmax, clipped)
    with style():
        if ax is None:
            fig = new_figure((4.8, 3.8))
            ax = fig.subplots(1, 1)
        else:
            fig = ax.figure
        mesh = _draw_values(ax, kind, xs, ys, x_edges, y_edges, masked, cmap, vmin, vmax)
        if colorbar:
            _colorbar(fig, ax, mesh, variable, dataset, spread, clipped)
        handles = _draw_failures(ax, dataset, data, bad, x, y, at, x_edges, y_edges)
        if stability:
            handles += _draw_stability(ax, dataset, xs, ys, x, y, at, x_edges, y_edges)
        if optimum is not None and masked.count():
            handles += _mark_optimum(ax, masked, "max" if optimum == "max" or (
                optimum == "auto" and variable in MAXIMISED) else "min", xs, ys)
        if handles:
            ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.18), frameon=False, fontsize=7)
        _set_scale(ax, "x", x_scale, xs)
        _set_scale(ax, "y", y_scale, ys)
        ax.set_xlabel(label(x, dataset[x].attrs if x in dataset.coords else None))
        ax.set_ylabel(label(y, dataset[y].attrs if y in dataset.coords else None))
        fixed = {d: float(data[d].values) for d in data.coords if d not in (x, y) and data[d].ndim == 0
                 and np.issubdtype(data[d].dtype, np.number)}
        if title is None and fixed:
            title = ", ".join(f"{k} = {v:g}" for k, v in fixed.items())
        if title:
            ax.set_title(title)

    return fig


def failure_reasons(dataset, data, bad, x, y, at) -> str:
    """The status names of the failed cells of a slice, comma-separated."""
    if "status" not in dataset.data_vars:
        return "non-finite value"

    table = {int(k): v for k, v in Status.table().items()}
    codes = np.asarray(_status_slice(dataset, data, dict(at or {}), x, y).values)[bad]
    names = sorted({table.get(int(c), f"code {int(c)}") for c in codes if int(c) != _ok_code()})
    if (codes == _ok_code()).any():
        names.append("non-finite value")
    return ", ".join(names)
