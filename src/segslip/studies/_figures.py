"""The figures of ``segslip paper`` (docs/model.md "The paper's headline, as a target"):
the three maps of each plane, and e* under the four dynamics choices on one colour
scale. Each marker sits only on the panel it belongs to."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from ..model import Status
from ..model.options import ACTUATORS
from ..plots import colour_note, field_spread, new_figure, plot_sweep, save_all, style
from ._output import save_figure
from ._words import DAMPING_WORDS, NORMALIZATION_WORDS

PANELS = ("cost_of_locomotion", "mobility", "performance_index")
PANEL_TITLES = {"cost_of_locomotion": "cost of locomotion e* (least is best)",
                "mobility": "mobility omega (largest is best)",
                "performance_index": "performance index PI (least is best)"}
#: what the refined optimum of each panel is, where the study refines one
REFINED = {"performance_index": "refined PI optimum"}


#: the collections drawn as one image each in the PDF: the maps' cells and their failed
#: cells (a vector quad per cell is slow to write and to open, and large); text, lines,
#: markers and colour bars stay vector
RASTERISED = ("values", "failures")


def _save_both(fig, out: Path, stem: str) -> list[Path]:
    """The figure as .png, then as .pdf with the layout the PNG's one draw computed
    (``plots.save_all``: the constrained layout is in figure fractions and points, the
    same for both) and the maps' cells rasterised at the PNG's dpi."""
    for ax in fig.axes:
        for mesh in ax.collections:
            if mesh.get_gid() in RASTERISED:
                mesh.set_rasterized(True)  # no effect on the PNG: Agg draws everything as pixels
    return save_figure(save_all, fig, [out / f"{stem}.png", out / f"{stem}.pdf"])  # never through a link


def _mark_refined(ax, point: dict, x: str, y: str, label: str) -> None:
    (marker,) = ax.plot([point[x]], [point[y]], marker="o", ms=9, mfc="none", mec="#D55E00", mew=2.0, ls="none",
                        zorder=7, label=label)
    marker.set_gid("refined_optimum")
    handles = list(ax.get_legend().legend_handles) if ax.get_legend() else []
    ax.legend(handles=handles + [marker], loc="upper center", bbox_to_anchor=(0.5, -0.18), frameon=False,
              fontsize=7)


def _mark_baseline(ax, baseline: float) -> None:
    """The straight leg's e* at the same gait, as a line across the e* colour bar."""
    mesh = next(c for c in ax.collections if c.get_gid() == "values")
    colorbar = mesh.colorbar
    low, high = mesh.norm.vmin, mesh.norm.vmax
    if colorbar is None or not low <= baseline <= high:
        return
    (line,) = colorbar.ax.plot([0.0, 1.0], [baseline, baseline], color="white", lw=2.0,
                               transform=colorbar.ax.get_yaxis_transform())
    line.set_gid("straight_baseline")
    line.set_label(f"white bar: straight leg at the same gait, e* = {baseline:.4g}")
    handles = list(ax.get_legend().legend_handles) if ax.get_legend() else []
    ax.legend(handles=handles + [line], loc="upper center", bbox_to_anchor=(0.5, -0.18), frameon=False, fontsize=7)


def plane_figure(dataset, default: dict, title: str, baseline: float | None = None):
    """e*, mobility and PI over one plane under the default options: each map's best
    cell starred (or its ties dotted) by ``plot_sweep``; the refined PI optimum circled
    on the PI map only.

    Parameters
    ----------
    dataset : xarray.Dataset
        The plane's sweep (default options).
    default : dict
        Its refined PI optimum (``optimum`` point and ``performance_index``).
    title : str
        The figure's title.
    baseline : float, optional
        The straight leg's e* at the same gait, marked on the e* colour bar (gid
        ``straight_baseline``) when it lies within its range.

    Returns
    -------
    matplotlib.figure.Figure
        Panels in the order of ``PANELS``; gids ``optimum``/``ties`` (each map's best
        cells) and ``refined_optimum`` (PI map only).
    """

    x, y = ("segment_ratio", "knee_angle") if "segment_ratio" in dataset.dims else ("p1", "p2")
    with style():
        fig = new_figure((13.5, 4.2))  # 2025 x 630 px at 150 dpi (tests/studies/test_paper.py)
        for ax, variable in zip(fig.subplots(1, 3), PANELS):
            plot_sweep(dataset, variable, x=x, y=y, ax=ax, title=PANEL_TITLES[variable])
            if variable == "cost_of_locomotion" and baseline is not None:
                _mark_baseline(ax, baseline)
            if variable in REFINED and default.get("optimum"):
                tied = any(line.get_gid() == "ties" for line in ax.get_lines())
                _mark_refined(ax, default["optimum"], x, y, f"{REFINED[variable]} {default['performance_index']:.4g}"
                              + (" (one of the ties)" if tied else ""))
        fig.suptitle(title)
    return fig


def figure_plane(out: Path, name: str, dataset, default: dict, title: str, baseline: float | None = None) -> list[Path]:
    """``plane_figure`` saved as ``fig_<name>.png`` and ``.pdf``."""
    return _save_both(plane_figure(dataset, default, title, baseline), out, f"fig_{name}")


LOAD_PANELS = ("peak_knee_torque", "peak_thigh_axial", "peak_shank_axial")
LOAD_TITLES = {"peak_knee_torque": "peak knee torque over the stance",
               "peak_thigh_axial": "peak thigh axial force", "peak_shank_axial": "peak shank axial force"}


def loads_figure(dataset, default: dict, title: str):
    """The internal loads over one lambda x phi0 plane (docs/model.md "Internal forces"):
    peak knee torque [m g l0] and the peak axial forces of thigh and shank [m g] of each
    design's passive gait, with the refined PI optimum circled on every panel (the design
    the study recommends, so its loads can be read off).

    Parameters
    ----------
    dataset : xarray.Dataset
        The plane's sweep with the ``internal_loads`` outputs.
    default : dict
        Its refined PI optimum (``optimum`` point and ``performance_index``).
    title : str
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
        Panels in the order of ``LOAD_PANELS``; gid ``refined_optimum`` on each.
    """
    with style():
        fig = new_figure((13.5, 4.2))
        for ax, variable in zip(fig.subplots(1, 3), LOAD_PANELS):
            plot_sweep(dataset, variable, x="segment_ratio", y="knee_angle", ax=ax, title=LOAD_TITLES[variable],
                       optimum=None)  # the least load is not a design goal: only the recommendation is marked
            if default.get("optimum"):
                _mark_refined(ax, default["optimum"], "segment_ratio", "knee_angle",
                              f"refined PI optimum {default['performance_index']:.4g}")
        fig.suptitle(title)
    return fig


def figure_loads(out: Path, name: str, dataset, default: dict, title: str) -> list[Path]:
    """``loads_figure`` saved as ``fig_<name>_loads.png`` and ``.pdf``."""
    return _save_both(loads_figure(dataset, default, title), out, f"fig_{name}_loads")


def _shared_range(datasets: dict) -> tuple[float, float]:

    values = []
    for _spec, dataset, _counts in datasets.values():
        cost = np.asarray(dataset["cost_of_locomotion"].values, dtype=float)
        ok = np.isfinite(cost)
        if "status" in dataset:
            ok &= np.asarray(dataset["status"].values) == Status.OK.code
        values.append(cost[ok])
    finite = np.concatenate(values) if values else np.array([])
    return (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)


def dynamics_figure(datasets: dict, title: str):
    """e* over lambda x phi0 (linear knee) under the four damping x normalisation
    choices, on one colour scale with one colour bar; grey cells are explained in each
    panel's legend (count and status).

    Parameters
    ----------
    datasets : dict
        ``(plane, damping, normalization) -> (spec, dataset, counts)``.
    title : str
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
    """

    chosen = {key: datasets[("linear_lambda_phi0", *key)] for key in itertools.product(DAMPING_WORDS,
                                                                                       NORMALIZATION_WORDS)}
    vmin, vmax = _shared_range(chosen)
    with style():
        fig = new_figure((10.0, 8.0))
        axes = fig.subplots(2, 2)
        mesh = None
        for ax, (damping, normalization) in zip(axes.ravel(), chosen):
            _spec, dataset, _counts = chosen[(damping, normalization)]
            grid = " x ".join(str(n) for n in dataset["cost_of_locomotion"].shape)
            plot_sweep(dataset, "cost_of_locomotion", x="segment_ratio", y="knee_angle", ax=ax, vmin=vmin,
                       vmax=vmax, colorbar=False,
                       title=f"{DAMPING_WORDS[damping]};\n{NORMALIZATION_WORDS[normalization]} ({grid} grid)")
            mesh = next(c for c in ax.collections if c.get_gid() == "values")
        colorbar = fig.colorbar(mesh, ax=axes.ravel().tolist(), shrink=0.8)
        note = colour_note(field_spread([vmin, vmax]), None)
        colorbar.set_label(r"cost of locomotion $e^*$ [-] (one scale for all four panels)" + (f"\n{note}" if note
                                                                                              else ""))
        fig.suptitle(title)
    return fig


def passive_map_figure(dataset, title: str):
    """The passive premise over a coarse lambda x phi0 map, for every actuator (one
    column each, ``segslip.cost.ACTUATORS``): top, the passive estimate's error against
    what the motors pay; bottom, PI ranked by that actuated cost, its best cell starred
    and the passive PI's best cell circled (does the design answer survive?).

    Parameters
    ----------
    dataset : xarray.Dataset
        ``<actuator>_error_percent``, ``<actuator>_performance_index``,
        ``performance_index`` and ``status`` over ``segment_ratio`` x ``knee_angle``.
    title : str
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
        Two rows of panels; on each bottom panel the gids ``optimum`` (that actuator's
        PI's best cell) and ``passive_optimum`` (the passive PI's best cell).
    """

    with style():
        fig = new_figure((4.2 * len(ACTUATORS), 8.0))
        axes = fig.subplots(2, len(ACTUATORS), squeeze=False)
        passive = _least_cell(dataset, "performance_index")
        for column, name in enumerate(ACTUATORS):
            error_ax, index_ax = axes[0][column], axes[1][column]
            plot_sweep(dataset, f"{name}_error_percent", x="segment_ratio", y="knee_angle", ax=error_ax,
                       optimum=None, cmap="magma", title=f"{name}: passive e* / actuated cost - 1 [%]")
            plot_sweep(dataset, f"{name}_performance_index", x="segment_ratio", y="knee_angle", ax=index_ax,
                       optimum="min", title=f"{name}: PI ranked by what the motors pay")
            if passive is not None:
                (marker,) = index_ax.plot([passive[0]], [passive[1]], marker="o", ms=11, mfc="none", mec="#D55E00",
                                          mew=2.0, ls="none", zorder=7, label="best cell of PI with the passive e*")
                marker.set_gid("passive_optimum")
                handles = list(index_ax.get_legend().legend_handles) if index_ax.get_legend() else []
                index_ax.legend(handles=handles + [marker], loc="upper center", bbox_to_anchor=(0.5, -0.18),
                                frameon=False, fontsize=7)
        fig.suptitle(title)
    return fig


def _least_cell(dataset, variable: str):
    values = np.asarray(dataset[variable].values, dtype=float)
    if "status" in dataset:
        values = np.where(np.asarray(dataset["status"].values) == Status.OK.code, values, np.nan)
    if not np.isfinite(values).any():
        return None
    i, j = np.unravel_index(int(np.nanargmin(values)), values.shape)
    return float(dataset["segment_ratio"].values[i]), float(dataset["knee_angle"].values[j])


def figure_passive_map(out: Path, dataset, title: str) -> list[Path]:
    """``passive_map_figure`` saved as ``fig_passive_premise.png`` and ``.pdf``."""
    return _save_both(passive_map_figure(dataset, title), out, "fig_passive_premise")


def figure_dynamics(out: Path, datasets: dict, title: str) -> list[Path]:
    """``dynamics_figure`` saved as ``fig_linear_cost_by_option.png`` and ``.pdf``."""
    return _save_both(dynamics_figure(datasets, title), out, "fig_linear_cost_by_option")
