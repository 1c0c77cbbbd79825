"""The study's trade-off front (docs/model.md "Constraints in design"): the default
linear-knee lambda x phi0 plane's designs that no other beats in cost, mobility and peak
knee torque at once, and where the performance index's answer sits on it.

The plane is the stored one (it holds the internal loads), so the front costs no new
sweep: ``segslip.sweep.front_of`` on its dataset, plus one fixed point (the straight leg).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..sweep import DEFAULT_OBJECTIVES, front_of, non_dominated


def front_summary(spec, dataset, optimum: dict | None, robot_unit: float | None = None) -> dict:
    """The front of the plane and the PI answer's place on it.

    Parameters
    ----------
    spec, dataset
        The plane (its spec and dataset, with ``peak_knee_torque``).
    optimum : dict, optional
        The refined PI optimum: ``optimum`` (its cell values), ``cost_of_locomotion``,
        ``mobility`` and ``peak_knee_torque`` [m g l0].
    robot_unit : float, optional
        The SI robot's torque unit [N m per m g l0], for the words.

    Returns
    -------
    dict
        ``front`` (``segslip.sweep.Front``, dropped from summary.json by the caller),
        ``size``, ``admissible``, ``recommended`` (the best PI cell, ``on_front``),
        ``optimum_dominated`` (whether a grid cell beats the refined optimum in all three),
        ``extremes`` (the front's cheapest, most mobile and lowest-torque designs),
        ``straight`` and ``torque_unit``.
    """
    front = front_of(spec, dataset, DEFAULT_OBJECTIVES)
    out = {"front": front, "objectives": list(front.objectives), "size": len(front.rows),
           "admissible": front.admissible_cells, "cells": front.cells, "recommended": front.recommended,
           "straight": front.straight, "torque_unit": robot_unit, "optimum_dominated": None, "extremes": {}}
    quantities = front.quantities
    for quantity, better in zip(quantities, front.better):
        pick = min if better == "lower" else max
        row = pick(front.rows, key=lambda r: r[quantity])
        out["extremes"][quantity] = {k: row[k] for k in ("segment_ratio", "knee_angle", *quantities)}
    if optimum and all(optimum.get(q) is not None for q in quantities):
        # a grid cell beats the optimum in all three only if a front cell does (dominance is
        # transitive, and every dominated cell is dominated by one on the front)
        signs = np.array([1.0 if b == "lower" else -1.0 for b in front.better])
        rows = np.array([[row[q] for q in quantities] for row in front.rows]) * signs
        point = np.array([optimum[q] for q in quantities]) * signs
        out["optimum_dominated"] = not bool(non_dominated(np.vstack([point, rows]))[0])
    return out


def front_figures(job: dict) -> list[Path]:
    """``plots.front_figure`` saved as ``fig_front.png`` and ``.pdf`` in ``job['out']``."""
    from ..plots import front_figure
    from ._figures import _save_both

    fig = front_figure(job["front"], title=job["title"])
    return _save_both(fig, Path(job["out"]), "fig_front")


def _fmt(value, digits: int = 4) -> str:
    return "-" if value is None else f"{value:.{digits}g}"


def front_lines(f: dict | None) -> list[str]:
    """summary.md's front section."""
    if not f:
        return ["(not computed)"]
    rec = f.get("recommended") or {}
    unit = f.get("torque_unit")

    def torque(value):
        return _fmt(value) + (f" m g l0 ({value * unit:.4g} N m for the 20 kg robot)" if unit and value else "")

    lines = [f"Of the plane's {f['cells']:,} designs, {f['admissible']:,} have a gait with all three numbers, and "
             f"**{f['size']} are on the front**: no other design has a lower e*, a higher mobility and a lower peak "
             "knee torque at once (`fig_front`)."]
    if rec:
        lines.append(f"The performance index's best cell (lambda = {rec['segment_ratio']:.3g}, phi0 = "
                     f"{rec['knee_angle']:.4g} deg: e* {_fmt(rec['cost_of_locomotion'])}, mobility "
                     f"{_fmt(rec['mobility'])}, knee torque {torque(rec['peak_knee_torque'])}) is "
                     f"{'on' if rec.get('on_front') else 'off'} the front"
                     + ("" if f.get("optimum_dominated") is None else
                        f"; the refined optimum is {'dominated by a grid cell' if f['optimum_dominated'] else 'beaten by no grid cell in all three'}")
                     + ". The index picks one point of the front by its weights; the front shows what the other "
                     "points trade.")
    lines += ["", "| front's extreme | lambda | phi0 [deg] | e* | mobility | peak knee torque [m g l0] |",
              "| --- | --- | --- | --- | --- | --- |"]
    names = {"cost_of_locomotion": "lowest e*", "mobility": "highest mobility", "peak_knee_torque": "lowest torque"}
    for quantity, row in f["extremes"].items():
        lines.append(f"| {names.get(quantity, quantity)} | {row['segment_ratio']:.3g} | {row['knee_angle']:.4g} | "
                     f"{_fmt(row['cost_of_locomotion'])} | {_fmt(row['mobility'])} | "
                     f"{_fmt(row['peak_knee_torque'])} |")
    straight = f.get("straight") or {}
    if straight.get("cost_of_locomotion") is not None:
        lines += ["", f"The straight leg of the same stiffness and gait has e* {_fmt(straight['cost_of_locomotion'])} "
                  "(no knee: no mobility, no knee torque); it is the dashed line of `fig_front`."]
    return lines
