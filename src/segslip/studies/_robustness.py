"""The robustness section of ``segslip paper`` (docs/model.md "Robustness in design"):
on the default lambda x phi0 planes of both knee legs, where the most robust designs
are, how robust the recommended design is against the straight leg at the same gait,
and whether Rummel & Seyfarth's (2008) claim, that segmented legs are more robust,
holds in this model.

Robustness is measured four ways, each larger-is-better (docs/model.md "Robustness of
one gait"): ``max_step_down`` and ``max_step_up``, the largest single step of the
ground the gait survives for 50 strides open loop [l0]; ``viability_measure``, the share
of touchdown angles that keep the gait's own apex in the viability kernel; and
``viable_fraction``, the kernel's share of the apex-height x angle grid at its energy.
The planes are coarse sweeps with the robustness outputs (``ROBUST_GRIDS``: each design
costs a viability kernel), each one task of the study's pool; the straight leg and the
recommended design are ``segslip.robustness`` on the same viability grid.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..gaits import robustness
from ..model import Status, build_ground, build_leg
from ..sweep import ROBUSTNESS_SCAN, SweepSpec, run_sweep

#: the robustness planes' grids: lambda x phi0 designs and the viability grid of each
#: (apex heights x touchdown angles over -10..70 deg); coarse, so the section adds a few
#: seconds to the study: its maps show where the robust designs lie, and the recommended
#: design and the straight leg are compared on the same viability grid
ROBUST_GRIDS = {"default": {"lambda": 9, "phi0": 12, "heights": 30, "angles": 33},
                "small": {"lambda": 3, "phi0": 3, "heights": 12, "angles": 9}}
#: the four measures, all larger-is-better, and their words
MEASURES = {"max_step_down": "largest step down survived [l0]", "max_step_up": "largest step up survived [l0]",
            "viability_measure": "viability measure at the gait's apex",
            "viable_fraction": "viability kernel's share of the grid"}
#: the measures the verdict on Rummel & Seyfarth's claim reads: the step tolerances and the
#: viability of the gait's own state (the kernel's share says more about the energy level)
VERDICT_MEASURES = ("max_step_down", "max_step_up", "viability_measure")
KINDS = ("linear-knee", "rotational-knee")
#: the measures the figure maps
FIGURE_MEASURES = VERDICT_MEASURES


def robustness_options(grid: dict) -> dict:
    """The sweep options of a robustness plane.

    Examples
    --------
    >>> robustness_options(ROBUST_GRIDS["small"])
    {'robustness': True, 'robustness_heights': 12, 'robustness_angles': 9}
    """
    return {"robustness": True, "robustness_heights": grid["heights"], "robustness_angles": grid["angles"]}


def robustness_task(job: dict) -> dict:
    """One knee leg's robustness plane: its sweep with the robustness outputs.

    Parameters
    ----------
    job : dict
        ``kind``, ``fixed``, ``axes``, ``options`` (``robustness_options``).

    Returns
    -------
    dict
        ``kind``, ``spec``, ``dataset`` (status, eigenvalue and the four measures,
        loaded), ``counts``, ``points``.
    """
    spec = SweepSpec.create(job["kind"], fixed=job["fixed"], axes=job["axes"], options=job["options"])
    run = run_sweep(spec, None, workers=1, progress=False)
    light = run.dataset[["status", "eigenvalue", *MEASURES]].load()
    return {"kind": job["kind"], "spec": spec, "dataset": light, "counts": run.counts, "points": run.points_computed}


def _finite(value) -> float | None:
    return None if value is None or not math.isfinite(float(value)) else float(value)


def design_robustness(kind: str, values: dict, gait: dict, grid: dict) -> dict:
    """``segslip.robustness`` of one design at the study's gait, on the planes' viability grid.

    Returns
    -------
    dict
        The four measures, ``steps_to_recover`` (None when infinite), ``eigenvalue`` and ``status``.
    """
    settings = {"leg": kind, **{k: v for k, v in {**gait, **values}.items()
                                if k not in ("speed", "height") and v is not None}}
    leg = build_leg(settings)
    found = robustness(leg, speed=gait["speed"], height=gait["height"], ground=build_ground(settings),
                       viability_heights=grid["heights"], viability_angles=np.linspace(-10.0, 70.0, grid["angles"]),
                       parallel=False)  # one core: the study's process forks its workers (no OpenMP before a fork)
    if not found.ok:
        return {"status": found.status, **{name: None for name in MEASURES}}
    return {"status": found.status, "max_step_down": found.max_step_down, "max_step_up": found.max_step_up,
            "viability_measure": found.measure, "viable_fraction": found.viable_fraction,
            "steps_to_recover": _finite(found.steps_to_recover), "eigenvalue": found.eigenvalue,
            "touchdown_angle_deg": found.touchdown_angle_deg}


def resolutions(grid: dict) -> dict:
    """The smallest difference of each measure that the computation resolves: a step's
    bisection tolerance (1e-4 l0), one touchdown angle of the viability grid for the
    measure, one cell of it for the kernel's share. A design beats the straight leg only
    by more than that (``_plane_facts``): a smaller difference is a tie of the grid.

    Examples
    --------
    >>> resolutions({"heights": 10, "angles": 20})["viability_measure"]
    0.05
    """
    return {"max_step_down": ROBUSTNESS_SCAN["step_tolerance"], "max_step_up": ROBUSTNESS_SCAN["step_tolerance"],
            "viability_measure": 1.0 / grid["angles"], "viable_fraction": 1.0 / (grid["heights"] * grid["angles"])}


def _plane_facts(dataset, straight: dict, grid: dict) -> dict:
    """Per measure: the best cell and its value, the range and median over the designs
    with a gait, and how many of them beat the straight leg by more than the measure's
    resolution (``resolutions``)."""
    resolution = resolutions(grid)
    ok = np.asarray(dataset["status"].values) == Status.OK.code
    facts = {"designs": int(ok.size), "with_gait": int(ok.sum())}
    for name in MEASURES:
        values = np.where(ok, np.asarray(dataset[name].values, dtype=float), np.nan)
        finite = values[np.isfinite(values)]
        if finite.size == 0:
            facts[name] = None
            continue
        index = np.unravel_index(int(np.nanargmax(values)), values.shape)
        best = {axis: float(dataset[axis].values[i]) for axis, i in zip(dataset[name].dims, index)}
        reference = straight.get(name)
        facts[name] = {"best": best, "best_value": float(values[index]), "min": float(finite.min()),
                       "median": float(np.median(finite)), "max": float(finite.max()),
                       "above_straight": None if reference is None else int((finite > reference + resolution[name]).sum()),
                       "below_straight": None if reference is None else int((finite < reference - resolution[name]).sum()),
                       "resolution": resolution[name], "designs": int(finite.size)}
    return facts


def verdict(facts: dict, straight: dict) -> dict:
    """Does "segmented legs are more robust" (Rummel & Seyfarth 2008) hold on a plane?
    Per measure of ``VERDICT_MEASURES`` it holds when most of the plane's designs with a
    gait beat the straight leg by more than the measure's resolution; overall "holds" when it holds on every one, "does not
    hold" on none, "mixed" otherwise.

    Examples
    --------
    >>> facts = {"max_step_down": {"above_straight": 9, "designs": 10},
    ...          "max_step_up": {"above_straight": 2, "designs": 10},
    ...          "viability_measure": {"above_straight": 6, "designs": 10}}
    >>> verdict(facts, {})["overall"]
    'mixed'
    """
    per = {}
    for name in VERDICT_MEASURES:
        found = facts.get(name)
        if not found or found["above_straight"] is None:
            per[name] = None
            continue
        per[name] = found["above_straight"] > found["designs"] / 2
    known = [v for v in per.values() if v is not None]
    overall = ("holds" if known and all(known) else "does not hold" if known and not any(known) else
               "mixed" if known else "undecided")
    return {"per_measure": per, "overall": overall,
            "rule": "per measure, most designs with a gait beat the straight leg at the same gait by more than the "
                    "measure's resolution (a step: 1e-4 l0; the measure: one touchdown angle of the grid)"}


def robustness_summary(results: dict, recommended: dict | None, gait: dict, grid_name: str,
                       straight: dict | None = None, recommended_numbers: dict | None = None) -> dict:
    """The section's numbers from the planes' results, the straight leg and the
    recommended design (both by ``segslip.robustness`` on the same viability grid).

    Parameters
    ----------
    results : dict
        Leg kind -> ``robustness_task`` result.
    recommended : dict or None
        The recommended design's ``point`` (segment_ratio, knee_angle) and ``which``.
    gait : dict
        The study's gait and leg values (``paper.DEFAULT_GAIT``, with the attachment).
    grid_name : str
        A key of ``ROBUST_GRIDS``.
    straight, recommended_numbers : dict, optional
        The straight leg's and the recommended design's ``design_robustness`` (computed
        here when not given).

    Returns
    -------
    dict
    """
    grid = ROBUST_GRIDS[grid_name]
    if straight is None:
        straight = design_robustness("straight", {}, gait, grid)
    planes = {kind: _plane_facts(result["dataset"], straight, grid) for kind, result in results.items()}
    out = {"grid": f"{grid['lambda']} x {grid['phi0']} designs, viability grid {grid['heights']} x {grid['angles']}",
           "measures": MEASURES, "strides": 50, "straight": straight, "planes": planes,
           "verdict": {kind: verdict(facts, straight) for kind, facts in planes.items()},
           "points": int(sum(result["points"] for result in results.values()))}
    if recommended and recommended.get("point"):
        point = recommended["point"]
        design = recommended_numbers
        if design is None or design.get("point") != point:
            design = design_robustness("linear-knee", dict(point), gait, grid)
        design = {k: v for k, v in design.items() if k != "point"}
        ratios = {name: (design[name] / straight[name] if design.get(name) is not None and straight.get(name)
                         else None) for name in MEASURES}
        out["recommended"] = {"which": recommended.get("which"), "point": point, **design,
                              "relative_to_straight": ratios}
    return out


def recommended_task(job: tuple) -> dict:
    """``design_robustness`` of the recommended design (a task of the study's pool), with its point."""
    point, gait, grid = job
    return {**design_robustness("linear-knee", dict(point), gait, grid), "point": point}


def recommended_point(plane_result: dict) -> dict | None:
    """The design ``paper.recommendation`` recommends from the default linear plane's
    result: its PI optimum when that gait is self-stable, else the self-stable optimum."""
    default = plane_result["optima"][0][1]
    stable = ((plane_result.get("stable") or {}).get("stable") or {})
    if not default.stable and stable.get("optimum"):
        return {"which": "best self-stable design", "point": stable["optimum"]}
    return {"which": "PI optimum", "point": default.parameters} if default.parameters else None


# ------------------------------------------------------------------------ figure
def robustness_figure(datasets: dict, straight: dict, recommended: dict | None, title: str):
    """The verdict's three measures over each knee leg's lambda x phi0 plane (rows: legs;
    columns: ``FIGURE_MEASURES``; the kernel's share, which hardly varies over a plane,
    is in the summary's table only), each map's largest cell starred (``plot_sweep``), the straight leg's
    value as a white bar on each colour bar (gid ``straight_baseline``) and the
    recommended design circled on the linear knee's maps (gid ``refined_optimum``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from ..plots import new_figure, plot_sweep, style
    from ._figures import _mark_refined

    with style():
        fig = new_figure((13.5, 4.3 * len(datasets)))
        axes = np.atleast_2d(fig.subplots(len(datasets), len(FIGURE_MEASURES)))
        for row, (kind, dataset) in zip(axes, datasets.items()):
            for ax, name in zip(row, FIGURE_MEASURES):
                plot_sweep(dataset, name, x="segment_ratio", y="knee_angle", ax=ax, title=f"{kind}: {MEASURES[name]}",
                           stability=False)
                if straight.get(name) is not None:
                    _straight_bar(ax, straight[name])
                if kind == "linear-knee" and recommended and recommended.get("point"):
                    _mark_refined(ax, recommended["point"], "segment_ratio", "knee_angle",
                                  f"recommended design ({recommended.get('which', '')})")
        fig.suptitle(title)
    return fig


def _straight_bar(ax, value: float) -> None:
    """The straight leg's value as a white bar across the colour bar (when in its range)."""
    mesh = next((c for c in ax.collections if c.get_gid() == "values"), None)
    colorbar = None if mesh is None else mesh.colorbar
    if colorbar is None:
        return
    low, high = mesh.norm.vmin, mesh.norm.vmax
    shown = min(max(value, low), high)  # outside the range: on the end it lies beyond, said in the label
    (line,) = colorbar.ax.plot([0.0, 1.0], [shown, shown], color="white", lw=2.0,
                               transform=colorbar.ax.get_yaxis_transform())
    line.set_gid("straight_baseline")
    where = "" if low <= value <= high else (" (below the range)" if value < low else " (above the range)")
    line.set_label(f"white bar: straight leg {value:.4g}{where}")
    handles = list(ax.get_legend().legend_handles) if ax.get_legend() else []
    ax.legend(handles=handles + [line], loc="upper center", bbox_to_anchor=(0.5, -0.18), frameon=False, fontsize=7)


def robustness_figures(job: dict) -> list[Path]:
    """``robustness_figure`` saved as ``fig_robustness.png`` and ``.pdf`` in ``job['out']``."""
    from ._figures import _save_both

    fig = robustness_figure(job["datasets"], job["straight"], job.get("recommended"), job["title"])
    return _save_both(fig, Path(job["out"]), "fig_robustness")


# ------------------------------------------------------------------------ words
def _fmt(value, digits: int = 4) -> str:
    return "-" if value is None else f"{value:.{digits}g}"


def _cell(best: dict) -> str:
    return f"lambda = {best['segment_ratio']:.3g}, phi0 = {best['knee_angle']:.4g} deg"


def robustness_lines(r: dict | None) -> list[str]:
    """summary.md's robustness section, plain words first, then a table."""
    if not r:
        return ["(not computed)"]
    straight = r["straight"]
    lines = []
    linear = r["planes"].get("linear-knee") or {}
    verdicts = r["verdict"]
    words = {"holds": "holds", "does not hold": "does not hold", "mixed": "holds only in part",
             "undecided": "cannot be decided"}
    rec = r.get("recommended")
    if rec and rec.get("max_step_down") is not None:
        lines.append(f"**The recommended design** ({_cell(rec['point'])}) survives a single step down of "
                     f"{rec['max_step_down']:.3g} leg lengths and a step up of {rec['max_step_up']:.2g} for 50 strides "
                     f"without control; the straight leg at the same gait survives {straight['max_step_down']:.3g} "
                     f"down and {straight['max_step_up']:.2g} up. At its own apex "
                     f"{100 * rec['viability_measure']:.0f} % of the touchdown angles keep it viable, against "
                     f"{100 * straight['viability_measure']:.0f} % for the straight leg.")
    for kind in KINDS:
        facts = r["planes"].get(kind)
        if not facts:
            continue
        down, up, measure = (facts.get(name) or {} for name in VERDICT_MEASURES)
        if not down:
            continue
        lines.append(f"**{kind}:** of its {facts['with_gait']} designs with a gait, {down['above_straight']} "
                     f"survive a larger step down than the straight leg ({down['below_straight']} a smaller one), "
                     f"{up['above_straight']} a larger step up ({up['below_straight']} a smaller one) and "
                     f"{measure['above_straight']} have a larger viability measure by more than one touchdown angle "
                     f"of the grid ({measure['below_straight']} a smaller one). The largest step down, "
                     f"{down['best_value']:.3g}, is at {_cell(down['best'])}; the largest step up, "
                     f"{up['best_value']:.2g}, at {_cell(up['best'])}; the largest measure, "
                     f"{measure['best_value']:.2f}, at {_cell(measure['best'])}.")
    answer = ", ".join(f"{words[verdicts[k]['overall']]} for the {k} leg" for k in KINDS if k in verdicts)
    named = {"max_step_down": "the step down", "max_step_up": "the step up", "viability_measure": "the measure"}
    parts = []
    for kind in KINDS:
        per = (verdicts.get(kind) or {}).get("per_measure") or {}
        better = [named[m] for m, v in per.items() if v]
        if per:
            parts.append(f"the {kind} leg is more robust on {', '.join(better) or 'none of them'}")
    lines.append(f"**Rummel & Seyfarth's claim** that segmented legs are more robust {answer} in this model "
                 f"(passive, lossless apex map, open loop, at the study's gait): {'; '.join(parts)}. The rule: on each "
                 "of the step down, the step up and the viability measure, most designs beat the straight leg by "
                 "more than the measure's resolution.")
    if linear:
        lines += ["", "| measure (larger is better) | straight leg | recommended design | linear knee: median "
                      "(best) | rotational knee: median (best) |", "| --- | --- | --- | --- | --- |"]
        rot = r["planes"].get("rotational-knee") or {}
        for name, label in MEASURES.items():
            lin, rt = linear.get(name) or {}, rot.get(name) or {}
            lines.append(f"| {label} | {_fmt(straight.get(name))} | {_fmt((rec or {}).get(name))} | "
                         f"{_fmt(lin.get('median'))} ({_fmt(lin.get('best_value'))}) | "
                         f"{_fmt(rt.get('median'))} ({_fmt(rt.get('best_value'))}) |")
    lines += ["", f"Grid: {r['grid']} (coarse: each design costs one viability kernel); "
                  "`fig_robustness` maps the step down, the step up and the measure, with the straight leg as a white bar on "
                  "each colour bar and the recommended design circled."]
    return lines
