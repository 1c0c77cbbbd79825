"""The units of work of ``segslip paper``, each run whole in one worker of the study's
process pool (or in this process without one): a sweep with everything that needs
only its own data (refined optima under the index options), a sensitivity sweep and
its optimum, the passive premise's coarse map. A task returns plain values and light
datasets, never a handle on a store. The figures (``plane_figures``,
``passive_map_figures``, ``dynamics_figures``) are drawn from those results by one
thread of the study's own process, so matplotlib's first-figure cost (fonts, mathtext,
about a CPU second) is paid once, not by every worker.

docs/model.md "The paper's headline, as a target", "Stability in design" and "Losses"
(passive_check).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..cost import cost_of, mobility_of, passive_check, performance_index_array
from ..model import options
from ..model.options import ACTUATORS
from ..gaits import fixed_point
from ..model import Status, build_ground, build_leg
from ..sweep import SweepSpec, refine_optimum, run_sweep, with_options

#: the stored outputs the refinements and the figures read (the rest stays in the store)
LIGHT = ("status", "thigh_length", "shank_length", "min_leg_length", "stance_mobility_integral", "stance_time",
         "cost_of_locomotion", "mobility", "performance_index", "eigenvalue", "stable", "touchdown_angle_deg",
         "peak_knee_torque", "peak_thigh_axial", "peak_shank_axial")


def sweep_light(kind: str, fixed: dict, axes: dict, store=None, options: dict | None = None):
    """One sweep run whole in this process.

    Parameters
    ----------
    kind, fixed, axes, options
        As ``SweepSpec.create`` takes them (``options``: e.g. ``internal_loads``).
    store : Path, optional
        Zarr store to write (overwritten), or None for memory only.

    Returns
    -------
    tuple
        (spec, light dataset (``LIGHT`` outputs, loaded), status counts, points computed,
        the run's one-line summary).
    """
    spec = SweepSpec.create(kind, fixed=fixed, axes=axes, options=options)
    run = run_sweep(spec, store, workers=1, overwrite=True, progress=False)
    light = run.dataset[[name for name in LIGHT if name in run.dataset]].load()
    return spec, light, run.counts, run.points_computed, run.summary()


def refine_under(spec: SweepSpec, light, options: dict, objective: str = "performance_index",
                 memo: dict | None = None):
    """``refine_optimum`` of a sweep under other index options (``with_options``:
    mobility and PI recomputed from the stored outputs, no sweep again); ``memo`` is
    shared between the refinements of one sweep (``refine_optimum``)."""
    option_spec, option_data = with_options(spec, light, **options)
    return refine_optimum(option_spec, option_data, objective, memo=memo)


def straight_baseline(gait: dict) -> dict:
    """e* of the straight leg (same r, damping ratio and rule) at the same gait and
    ground: the baseline every knee design is compared with.

    Parameters
    ----------
    gait : dict
        Flat gait, leg and ground values (``paper.DEFAULT_GAIT``).
    passive : FixedPoint, optional
        The passive gait of this leg at this apex, if the caller has solved it.

    Returns
    -------
    dict
        ``cost_of_locomotion``, ``touchdown_angle_deg``, ``eigenvalue``, ``status``.
    """
    leg = build_leg({"leg": "straight", "stiffness": gait["stiffness"], "damping_ratio": gait["damping_ratio"]})
    point = fixed_point(leg, speed=gait["speed"], height=gait["height"], ground=build_ground(gait))
    record = cost_of(point)
    return {"leg": leg.to_dict(), "status": point.status, "cost_of_locomotion": record.cost_of_locomotion,
            "touchdown_angle_deg": point.touchdown_angle_deg if point.ok else None,
            "eigenvalue": point.eigenvalue if point.ok else None}


def passive_error(kind: str, leg_values: dict, gait: dict, passive=None) -> dict:
    """The passive estimate e* against the actuated lossy gait at the same apex
    (``segslip.cost.passive_check``) for one design.

    Parameters
    ----------
    kind : str
        Leg kind.
    leg_values : dict
        The leg's own values (segment ratio, knee angle, p1, p2, ...).
    gait : dict
        Flat gait, leg and ground values (``paper.DEFAULT_GAIT``).

    Returns
    -------
    dict
        ``passive_cost``, ``actuated_cost``, ``relative_error`` (passive / actuated - 1),
        ``status`` and ``reason`` under the default actuator, and ``actuators``: the
        same (and the magnitude, peak output and power, stability) for every actuator.
    """
    leg = build_leg({"leg": kind, "stiffness": gait["stiffness"], "damping_ratio": gait["damping_ratio"],
                     **leg_values})
    ground = build_ground(gait)
    if passive is None:
        passive = fixed_point(leg, speed=gait["speed"], height=gait["height"], ground=ground)
    checks = {name: passive_check(leg, speed=gait["speed"], height=gait["height"], ground=ground, actuator=name,
                                  passive_gait=passive if passive.ok else None) for name in ACTUATORS}
    check = checks[options.SETTINGS["actuator"].default]
    return {"leg": leg.to_dict(), "status": check.status, "reason": check.reason, "actuator": check.actuator,
            "damping_ratio": gait["damping_ratio"], "passive_cost": check.passive_cost,
            "actuated_cost": check.actuated_cost, "relative_error": check.relative_error,
            "actuators": {name: {"status": c.status, "reason": c.reason, "actuated_cost": c.actuated_cost,
                                 "relative_error": c.relative_error, "magnitude": c.magnitude,
                                 "peak_actuator": (c.actuated or {}).get("peak_actuator"),
                                 "peak_actuator_power": (c.actuated or {}).get("peak_actuator_power"),
                                 "stable": (c.actuated or {}).get("stable")}
                          for name, c in checks.items()}}


def plane_task(job: dict) -> dict:
    """A plane of the study: its sweep (into its store for the default options), its
    refined optimum under each index-option combination, and, for a stored plane, the
    cost-only optimum, the figure, and the self-stable optimum when ``job`` asks
    (``stable``).

    Parameters
    ----------
    job : dict
        ``kind``, ``fixed``, ``axes``, ``store``, ``combos`` (list of (row, index
        options)), and optional ``cost_only``, ``figure`` ((out, name, title, gait)),
        ``stable`` (index options).

    Returns
    -------
    dict
        ``spec``, ``dataset`` (light), ``counts``, ``points``, ``summary``, ``optima``
        (OptimumResult per combo row), and the asked extras.
    """
    spec, light, counts, points, summary = sweep_light(job["kind"], job["fixed"], job["axes"], job.get("store"),
                                                       job.get("options"))
    memo: dict = {}  # the plane's designs solved once for all its refinements (the gait ignores index options)
    optima = [(row, refine_under(spec, light, options, memo=memo)) for row, options in job["combos"]]
    result = {"spec": spec, "dataset": light, "counts": counts, "points": points, "summary": summary,
              "optima": optima, "files": []}
    default = optima[0][1]
    if job.get("cost_only"):
        result["cost_only"] = refine_optimum(spec, light, "cost_of_locomotion", memo=memo)
    if job.get("stable") is not None:
        result["stable"] = stable_optimum(spec, light, job["stable"], default, memo)
    if job.get("figure"):  # what its figures need; the study's one drawing thread draws them (plane_figures)
        out, name, title, gait = job["figure"]
        result["figure"] = {"out": out, "name": name, "title": title,
                            "baseline": straight_baseline(gait)["cost_of_locomotion"],
                            "best": {"optimum": default.parameters, "performance_index": default.value}}
        if "peak_knee_torque" in light:
            result["loads"] = loads_summary(light, default)
    return result


def plane_figures(result: dict) -> list[Path]:
    """The figures of a stored plane from its ``plane_task`` result: the plane's map and,
    when the plane has internal loads, their figure.

    Returns
    -------
    list of Path
        The files written (PNG and PDF of each figure).
    """
    from ._figures import figure_loads, figure_plane
    from ._summary import loads_title

    figure, light = result["figure"], result["dataset"]
    out, name, title, best = Path(figure["out"]), figure["name"], figure["title"], figure["best"]
    files = figure_plane(out, name, light, best, title, figure["baseline"])
    if "peak_knee_torque" in light:
        files += figure_loads(out, name, light, best, loads_title(title))
    return files


def loads_summary(light, default) -> dict:
    """The internal loads of a plane (docs/model.md "Internal forces"): their range over
    the plane's gaits, and the loads at the grid cell of the refined optimum (the cell the
    refinement started from; the optimum itself is between cells).

    Returns
    -------
    dict
        ``range`` (name -> [least, largest] over ok cells), ``at_grid_optimum`` (name ->
        value) and that cell.
    """
    cell = dict(default.grid_parameters)
    at = light.sel({name: value for name, value in cell.items()}, method="nearest")
    names = ("peak_knee_torque", "peak_thigh_axial", "peak_shank_axial")
    ranges = {}
    for name in names:
        values = np.asarray(light[name].values, dtype=float)
        finite = values[np.isfinite(values)]
        ranges[name] = [float(finite.min()), float(finite.max())] if finite.size else [None, None]
    return {"range": ranges, "grid_optimum": cell, "at_grid_optimum": {name: float(at[name]) for name in names}}


def stable_optimum(spec: SweepSpec, light, options: dict, unconstrained, memo: dict | None = None) -> dict:
    """The self-stable optimum (|eigenvalue| < 1) beside the unconstrained one: the
    refinement under the sweep's ``require_stable`` index option (``with_options``), which
    ranks only self-stable designs (docs/model.md "Stability in design").

    Returns
    -------
    dict
        ``unconstrained`` and ``stable`` rows (optimum, PI, e*, omega, eigenvalue, stable,
        ties), ``route`` and the count of self-stable grid cells.
    """
    stable_cells = np.asarray(light["stable"].values, dtype=bool)
    found = refine_under(spec, light, {**options, "require_stable": True}, memo=memo)
    return {"unconstrained": stability_row(unconstrained), "stable": stability_row(found),
            "route": "refine_optimum with require_stable = true (only |eigenvalue| < 1 is ranked)",
            "stable_cells": int(stable_cells.sum()), "cells": int(stable_cells.size)}


def stability_row(optimum) -> dict:
    """An optimum with its gait's eigenvalue, stability and ties (``OptimumResult``)."""
    return {"optimum": optimum.parameters, "grid_optimum": optimum.grid_parameters,
            "performance_index": optimum.value, "cost_of_locomotion": optimum.cost_of_locomotion,
            "mobility": optimum.mobility, "on_boundary": optimum.on_boundary, "eigenvalue": optimum.eigenvalue,
            "stable": optimum.stable, "ties": tie_words(optimum)}


def tie_words(optimum) -> dict:
    """How many grid cells tie with the best, and in words (``OptimumResult.ties``)."""
    ties = optimum.ties or {}
    return {"count": ties.get("count"), "description": ties.get("description")}


def sweep_task(job: dict) -> dict:
    """A sweep alone (``sweep_light``): ``spec``, light ``dataset``, ``counts``, ``points``."""
    spec, light, counts, points, summary = sweep_light(job["kind"], job["fixed"], job["axes"], job.get("store"),
                                                       job.get("options"))
    return {"spec": spec, "dataset": light, "counts": counts, "points": points, "summary": summary}


def sensitivity_task(job: dict) -> dict:
    """One row of the sensitivity table: a sweep on the sensitivity grid with one value
    changed, and its refined PI optimum (PI normalised over its own grid)."""
    spec, light, counts, points, _summary = sweep_light(job["kind"], job["fixed"], job["axes"])
    optimum = refine_optimum(spec, light)
    cost = np.asarray(light["cost_of_locomotion"].values, dtype=float)
    finite = cost[np.isfinite(cost)]
    return {"optimum": optimum, "counts": counts, "points": points,
            "cost_spread": float(finite.max() / finite.min() - 1.0) if finite.size else None}


def passive_map_task(job: dict) -> dict:
    """The passive premise over a coarse lambda x phi0 map: at every cell the passive
    estimate e* against the actuated lossy gait (``passive_check``), and the PI best
    cell with either cost (mobility of the passive gait in both, over the same cells).

    Each cell's gait is ``segslip.fixed_point`` (the single-gait solver, like
    ``passive_check`` itself; no sweep), so on a cold numba cache this task compiles the
    single-gait and actuated kernels while the other worker compiles the sweep's.

    Parameters
    ----------
    job : dict
        ``fixed``, ``axes`` (the coarse grid, as ``SweepSpec.create`` takes them), ``gait``
        (flat gait values), optional ``figure`` ((out, title)).

    Returns
    -------
    dict
        ``dataset`` (xarray: ``status``, ``cost_of_locomotion``, ``mobility``,
        ``performance_index`` and the passive/actuated variables), ``cells`` (one dict per
        cell), ``points``, ``files``.
    """
    spec = SweepSpec.create("linear-knee", fixed=job["fixed"], axes=job["axes"])
    cells = [_passive_cell(spec, index, job["gait"]) for index in np.ndindex(*spec.shape)]
    data = _passive_dataset(spec, cells)
    result = {"spec": spec, "dataset": data, "cells": cells, "points": 2 * len(cells), "files": []}
    if job.get("figure"):  # drawn by passive_map_figures, in the study's drawing thread
        result["figure"] = job["figure"]
    return result


def passive_map_figures(result: dict) -> list[Path]:
    """The passive premise's figure from a ``passive_map_task`` result (its ``figure``:
    (out, title)).

    Returns
    -------
    list of Path
    """
    from ._figures import figure_passive_map

    out, title = result["figure"]
    return figure_passive_map(Path(out), result["dataset"], title)


def _passive_cell(spec: SweepSpec, index: tuple, gait: dict) -> dict:
    """One cell of the passive map: the passive gait's e* and mobility, and passive_check."""
    where = {axis.name: float(axis.values[i]) for axis, i in zip(spec.axes, index)}
    values = {k: spec.fixed_values[k] for k in ("p1", "p2")}
    leg = build_leg({"leg": spec.kind, "stiffness": gait["stiffness"], "damping_ratio": gait["damping_ratio"],
                     **values, **where})
    point = fixed_point(leg, speed=gait["speed"], height=gait["height"], ground=build_ground(gait))
    opts = spec.option_values
    omega = mobility_of(leg, point, omega_at=opts["omega_at"], omega_units=opts["omega_units"]) if point.ok else None
    check = passive_error(spec.kind, {**values, **where}, gait, point)  # the gait solved above, not again
    return {"index": list(index), **where, "status": check["status"], "gait_status": point.status,
            "passive_cost": check["passive_cost"], "actuated_cost": check["actuated_cost"],
            "relative_error": check["relative_error"], "mobility": omega,
            "actuators": {name: {k: row[k] for k in ("status", "actuated_cost", "relative_error")}
                          for name, row in check["actuators"].items()}}


def _passive_dataset(spec: SweepSpec, cells: list[dict]):
    """The passive map's cells as a labelled dataset (the sweep's axis attributes), with
    PI (eq. 19 over these cells) under the passive and under the actuated cost."""
    import xarray as xr

    def grid(name):
        values = np.full(spec.shape, np.nan)
        for cell in cells:
            if cell[name] is not None:
                values[tuple(cell["index"])] = cell[name]
        return values

    ok = np.isfinite(grid("relative_error")) & np.isfinite(grid("mobility"))
    status = np.full(spec.shape, Status.OK.code, dtype=np.int16)
    for cell in cells:  # the gait's failure, else the check's
        failed = cell["gait_status"] if cell["gait_status"] != "ok" else cell["status"]
        status[tuple(cell["index"])] = Status.from_name(failed).code if failed != "ok" else Status.OK.code
    opts = spec.option_values
    dims = tuple(axis.name for axis in spec.axes)
    coords = {axis.name: (axis.name, np.asarray(axis.values, dtype=float), {"scale": axis.scale})
              for axis in spec.axes}
    passive, actuated, omega = (np.where(ok, grid(name), np.nan) for name in ("passive_cost", "actuated_cost",
                                                                             "mobility"))
    index = {name: performance_index_array(cost, omega, opts["w_e"], opts["w_omega"], opts["form"])
             for name, cost in (("passive", passive), ("actuated", actuated))}
    error = np.where(ok, grid("relative_error"), np.nan)
    per_actuator = {}
    for name in ACTUATORS:  # each actuator's cost and error (NaN where its gait is not ok)
        def of(key, name=name):
            values = np.full(spec.shape, np.nan)
            for cell in cells:
                value = cell["actuators"][name][key]
                if value is not None and np.isfinite(omega[tuple(cell["index"])]):
                    values[tuple(cell["index"])] = value
            return values

        cost = of("actuated_cost")
        per_actuator[f"{name}_cost"] = (dims, cost, {"long_name": f"actuated cost, {name}", "units": "-"})
        per_actuator[f"{name}_error_percent"] = (dims, 100.0 * of("relative_error"),
                                                 {"long_name": f"passive e* / actuated cost - 1, {name}",
                                                  "units": "%"})
        per_actuator[f"{name}_performance_index"] = (
            dims, performance_index_array(cost, omega, opts["w_e"], opts["w_omega"], opts["form"]),
            {"long_name": f"PI with the actuated cost, {name}", "units": "-"})
    return xr.Dataset({**per_actuator,
        "status": (dims, status),
        "cost_of_locomotion": (dims, passive, {"long_name": "passive cost of locomotion e*", "units": "-"}),
        "mobility": (dims, omega, {"long_name": "mobility omega of the passive gait", "units": "-"}),
        "performance_index": (dims, index["passive"], {"long_name": "PI with the passive e*", "units": "-"}),
        "actuated_cost": (dims, actuated, {"long_name": "actuated cost of locomotion e*", "units": "-"}),
        "actuated_performance_index": (dims, index["actuated"], {"long_name": "PI with the actuated e*",
                                                                 "units": "-"}),
        "passive_relative_error": (dims, error, {"long_name": "passive e* / actuated e* - 1", "units": "-"}),
        "passive_error_percent": (dims, 100.0 * error, {"long_name": "passive e* / actuated e* - 1",
                                                        "units": "%"})}, coords=coords)


def _finite(value) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def best_cell(dataset, variable: str) -> dict | None:
    """The grid cell of least ``variable`` (NaN cells and failed ``status`` skipped).

    Parameters
    ----------
    dataset : xarray.Dataset
        A sweep-like dataset (coordinates = axes).
    variable : str
        What to minimise.

    Returns
    -------
    dict or None
        Axis name -> value of the best cell; None when no cell is usable.

    Examples
    --------
    >>> import numpy as np, xarray as xr
    >>> data = xr.Dataset({"v": (("a",), np.array([2.0, np.nan, 1.0]))}, coords={"a": [0.1, 0.2, 0.3]})
    >>> best_cell(data, "v")
    {'a': 0.3}
    """
    values = np.asarray(dataset[variable].values, dtype=float)
    ok = np.isfinite(values)
    if "status" in dataset:
        ok &= np.asarray(dataset["status"].values) == Status.OK.code
    if not ok.any():
        return None
    index = np.unravel_index(int(np.argmin(np.where(ok, values, math.inf))), values.shape)
    dims = dataset[variable].dims
    return {dim: float(dataset[dim].values[i]) for dim, i in zip(dims, index)}


def dynamics_figures(job: dict) -> list[Path]:
    """``figure_dynamics`` of the four linear-knee planes (light datasets)."""
    from ._figures import figure_dynamics

    return figure_dynamics(Path(job["out"]), job["datasets"], job["title"])
