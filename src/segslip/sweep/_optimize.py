"""The bounded continuous optimiser: the best cell of a sweep, refined by Nelder-Mead
with bounds (docs/model.md "Mobility and performance index", eq. 19), under the spec's
stability requirement (docs/model.md "Stability in design"), with the optimum's
eigenvalue and the grid cells that tie with the best."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..model import options
from ._constraints import QUANTITIES, limits, with_constraints
from ._evaluate import _actuated as actuated_outputs
from ._evaluate import _internal_loads as load_outputs
from ._evaluate import admissible, constrained, index_of, point_rows, ranked_cost, solve_points
from ._execute import run_sweep
from ._nothing import explain
from ._outputs import ACTUATED_OUTPUTS
from ._robust import robustness_outputs
from ._spec import OUTPUT_SETTINGS, SweepSpec

OBJECTIVES = ("performance_index", "cost_of_locomotion")
#: the settings a design's packed row, gait and storage rule depend on (not the index options)
_DESIGN_SETTINGS = frozenset(name for name, setting in options.SETTINGS.items()
                             if setting.group in ("leg", "gait", "ground", "robot"))
#: Grid cells whose objective is within TIE_RTOL (relative to the objective's scale) of
#: the best tie with it. e* is integrated to loss_rtol = 1e-9 and the gait solved to a
#: residual of ~1e-12 (``segslip.stride_map.DEFAULT_TOLERANCES``), so one design reached
#: by two parameter sets (p1 = p2: the same straight spring) gives objectives that agree
#: to ~1e-9; 1e-6 is a thousand times that, and far below the differences between
#: distinct neighbouring cells of any useful grid (1e-4 and more).
TIE_RTOL = 1e-6
#: how many tied cells ``OptimumResult.ties`` lists by their parameters
TIES_LISTED = 20
#: the objective Nelder-Mead sees at a design without a gait, and (plus |eigenvalue|,
#: so the search is pushed towards stability) at one the stability requirement excludes:
#: worse than any admissible design
FAILED_VALUE = 2e6
EXCLUDED_VALUE = 1e6
#: a limit is active when the optimum's slack is within this share of the limit: the
#: penalty search ends within ~1e-7 of a binding limit (its shortfall is relative), and a
#: limit 0.1 % away from the optimum does not shape it
ACTIVE_RTOL = 1e-3


@dataclass(frozen=True)
class OptimumResult:
    """The optimum of a spec's objective: the best grid cell and the refined point.

    Parameters
    ----------
    objective : str
        ``performance_index`` or ``cost_of_locomotion``.
    parameters : dict
        The refined point (axis name -> value).
    value, cost_of_locomotion, mobility : float or None
        The objective, the ranked cost (e*, or actuated_cost under the option ``cost =
        "actuated"``) and omega there.
    grid_parameters : dict
        The best grid cell.
    grid_value : float or None
        The objective at that cell.
    fixed_points, grid_points : int
        Fixed points the optimiser solved, and the grid's size.
    on_boundary : list of str
        Axes where the optimum sits on the grid's edge.
    converged : bool
        scipy's verdict, and False when other grid cells tie with the best (the answer is
        then not unique: see ``ties``).
    message : str
        scipy's message, and a word on the ties and the stability requirement.
    options : dict
        Index options (``require_stable`` and ``stability_margin`` among them) and the
        grid's normalisers.
    eigenvalue : float or None
        The energy-level eigenvalue of the refined optimum's gait.
    stable : bool or None
        Whether that gait is self-stable (|eigenvalue| < 1).
    ties : dict
        The grid cells whose objective is within ``TIE_RTOL`` of the best cell's:
        ``count``, ``rtol``, ``description`` (in words, e.g. "the whole p1 = p2 diagonal
        ties (9 cells)") and ``cells`` (the first ``TIES_LISTED``, axis name -> value).
    excluded_cells : int
        Grid cells with a gait that the requirements (``require_stable``,
        ``min_step_down``) excluded.
    nothing_admissible : dict or None
        When no cell is admissible: why, and what to change (``_nothing.explain``:
        the counts by rule, the design closest to admissible, the gait values where it is
        admissible, and ``line``, all of it in words, also the ``message``). None when an
        optimum was found.
    max_step_down : float or None
        With ``min_step_down``: the largest step down [l0] the refined optimum's gait
        survives (``segslip.robustness``'s route); None otherwise.
    constraints : list of dict
        Each constraint given (``segslip.sweep.CONSTRAINTS``), at the refined optimum:
        ``setting`` and ``limit`` as given, ``quantity``, its ``value`` there (in the
        limit's units), ``slack`` (how far inside the limit, >= 0), ``active`` (the
        optimum sits on the limit: slack within ``ACTIVE_RTOL`` of it) and
        ``without_it``: when the grid's best design without this constraint breaks it
        (the limit changes the grid's answer), that design (its cell, objective, ranked
        cost, mobility and value of the quantity): what relaxing the limit would buy;
        None otherwise.
    quantities : dict
        The refined optimum's value of every quantity a constraint can limit
        (``segslip.sweep.QUANTITIES``, model units; ``<name>_si`` beside it with a robot),
        whether or not a constraint was given (None where undefined, e.g. no knee).
    """

    objective: str
    parameters: dict
    value: float | None
    cost_of_locomotion: float | None
    mobility: float | None
    grid_parameters: dict
    grid_value: float | None
    fixed_points: int
    grid_points: int
    on_boundary: list
    converged: bool
    message: str
    options: dict
    eigenvalue: float | None = None
    stable: bool | None = None
    ties: dict = dataclasses.field(default_factory=dict)
    excluded_cells: int = 0
    nothing_admissible: dict | None = None
    max_step_down: float | None = None
    constraints: list = dataclasses.field(default_factory=list)
    quantities: dict = dataclasses.field(default_factory=dict)

    def to_dict(self) -> dict:
        """Every field as a plain dict."""
        return dataclasses.asdict(self)


def _finite_or_none(value) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def _check_objective(objective: str) -> None:
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {', '.join(map(repr, OBJECTIVES))}; got {objective!r}")


class _Objective:
    """The objective at a point of the unit box over the swept axes (log axes in log
    space); e* and omega normalised by the grid's own min(e*) and max(omega)."""

    def __init__(self, spec: SweepSpec, best: tuple, objective: str, min_cost: float, max_omega: float,
                 memo: dict | None = None) -> None:
        self.spec, self.best, self.objective = spec, best, objective
        self.memo = {} if memo is None else memo
        self.min_cost, self.max_omega = min_cost, max_omega
        self.opts = spec.option_values
        self.axes = [a for a in spec.axes if len(a.values) > 1]
        self.logs = [a.scale == "log" for a in self.axes]
        self.lows = np.array([math.log(min(a.values)) if lg else min(a.values) for a, lg in zip(self.axes, self.logs)])
        highs = np.array([math.log(max(a.values)) if lg else max(a.values) for a, lg in zip(self.axes, self.logs)])
        self.span = np.where(highs > self.lows, highs - self.lows, 1.0)
        self.count = 0
        self.limits = limits(spec)
        self._cache: dict = {}

    def unit(self, parameters: dict) -> np.ndarray:
        return np.array([((math.log(parameters[a.name]) if lg else parameters[a.name]) - lo) / sp
                         for a, lg, lo, sp in zip(self.axes, self.logs, self.lows, self.span)])

    def point_of(self, z) -> dict:
        raw = self.lows + np.clip(z, 0.0, 1.0) * self.span
        point = self.spec.point(self.best)
        point.update({a.name: (math.exp(v) if lg else float(v)) for a, lg, v in zip(self.axes, self.logs, raw)})
        return point

    def _packed(self, point: dict):
        """``point_rows`` of one point, kept in the shared memo by the point's design (its
        leg, gait, ground and robot settings): refinements under other index options
        meet the same designs."""
        design = ("design", self.spec.kind, *sorted((name, value) for name, value in point.items()
                                                    if name in _DESIGN_SETTINGS))
        packed = self.memo.get(design)
        if packed is None:
            packed = self.memo[design] = point_rows(self.spec, [point])
        return packed

    def evaluate(self, z) -> dict:
        key = tuple(np.round(np.asarray(z, dtype=float), 15))
        if key not in self._cache:
            point = self.point_of(z)
            rows, speeds, heights, storages = self._packed(point)
            data = solve_points(rows, speeds, heights, np.array([storages[0] == "lost"]), self.opts["omega_at"],
                                self.opts["omega_units"], self.memo)
            self.count += 1
            needed = {name for limit in self.limits for name in limit.constraint.of.needs}
            if self.opts["cost"] == "actuated":  # ranked by what the motors pay
                needed.add("actuated_cost")
            data = design_outputs(self.spec, point, rows, data, needed)
            cost, omega = float(ranked_cost(self.spec, data)[0]), float(data["mobility"][0])
            eigenvalue = float(data["eigenvalue"][0])
            value = cost if self.objective == "cost_of_locomotion" else (
                self.opts["w_omega"] * omega / self.max_omega + self.opts["w_e"] * cost / self.min_cost)
            measured = {limit.name: float(limit.constraint.of.values(data)[0]) for limit in self.limits}
            self._cache[key] = {"value": value, "cost": cost, "omega": omega, "point": point,
                                "eigenvalue": eigenvalue, "limited": measured, "data": data,
                                "max_step_down": measured.get("min_step_down", math.nan),
                                "admissible": bool(admissible(self.spec, data)[0])}
        return self._cache[key]

    def scalar(self, z) -> float:
        found = self.evaluate(z)
        if not math.isfinite(found["value"]):
            return FAILED_VALUE  # a failed design is worse than any gait
        if not found["admissible"]:  # excluded by a requirement: worse than any admissible design
            return EXCLUDED_VALUE + self.shortfall(found)
        return found["value"]

    def shortfall(self, found: dict) -> float:
        """How far an excluded design is from admissible, so the search is pushed back:
        |eigenvalue| under require_stable, plus each constraint's relative shortfall."""
        penalty = abs(found["eigenvalue"]) if self.opts["require_stable"] else 0.0
        for limit in self.limits:
            penalty += limit.constraint.shortfall(found["limited"][limit.name], limit.value)
        return penalty


def design_outputs(spec: SweepSpec, point: dict, rows, data: dict, needed) -> dict:
    """One design's standard outputs with the optional ones ``needed`` added, each by
    the sweep's own route (so a refined design is judged as a cell is): the actuated gait,
    the internal loads, the steps and (only when needed) the viability kernel."""
    data = dict(data)
    if needed & set(ACTUATED_OUTPUTS):
        data.update(actuated_outputs(spec, [point], rows, data))
    if "peak_knee_torque" in needed:
        data.update(load_outputs(spec, [point], rows, data))
    if needed & {"max_step_down", "viability_measure"}:
        data.update(robustness_outputs(spec, [point], rows, data, viability="viability_measure" in needed))
    return data


def _minimize(goal: _Objective, z0: np.ndarray, xatol: float, fatol: float, max_evaluations: int):
    """(best z, converged, message) of bounded Nelder-Mead from z0 (scipy)."""
    from scipy.optimize import minimize

    simplex_step = np.array([min(0.5, 1.5 / max(len(a.values) - 1, 1)) for a in goal.axes])
    initial = [z0]
    for k in range(len(goal.axes)):
        z = z0.copy()
        z[k] = z[k] + simplex_step[k] if z[k] + simplex_step[k] <= 1.0 else z[k] - simplex_step[k]
        initial.append(z)
    result = minimize(goal.scalar, z0, method="Nelder-Mead", bounds=[(0.0, 1.0)] * len(goal.axes),
                      options={"xatol": xatol, "fatol": fatol, "maxfev": max_evaluations,
                               "initial_simplex": np.array(initial)})
    return np.clip(result.x, 0.0, 1.0), bool(result.success), str(result.message)


def _grid_objective(spec: SweepSpec, dataset, objective: str) -> tuple[np.ndarray, np.ndarray]:
    """The objective over the grid with the cells the requirements (``require_stable``,
    the constraints) exclude set to NaN (treated like failed cells), and the mask of the
    excluded cells that have a gait. A dataset without ``eigenvalue`` is accepted when
    the spec does not require stability; one without an output a constraint limits is
    refused, naming the sweep option that stores it."""
    if spec.option_values["require_stable"] and "eigenvalue" not in dataset.data_vars:
        raise ValueError("require_stable needs the sweep's eigenvalue, which the dataset does not hold")
    if objective == "performance_index":  # under this spec's options, whatever the dataset's were
        values = index_of(spec, np.asarray(ranked_cost(spec, dataset)), dataset["mobility"].values, dataset)
    else:  # the ranked cost: e*, or actuated_cost under cost = "actuated"
        values = np.asarray(ranked_cost(spec, dataset), dtype=float)
    if not constrained(spec):
        return values, np.zeros(values.shape, dtype=bool)
    keep = admissible(spec, dataset)
    with_gait = np.asarray(dataset["status"].values) == 0
    return np.where(keep, values, np.nan), ~keep & with_gait


def _tie_scale(spec: SweepSpec, objective: str, best: float) -> float:
    """The magnitude the tie tolerance is relative to: |best|, and for the index at least
    the sum of |weights| (each normalised term of eq. 19 is of order its weight, and the
    best index can be near 0)."""
    if objective == "cost_of_locomotion":
        return abs(best)
    opts = spec.option_values
    return max(abs(best), abs(opts["w_e"]) + abs(opts["w_omega"]))


def _describe_ties(spec: SweepSpec, cells: np.ndarray) -> str:
    """The tied cells in words: one cell, the whole p1 = p2 diagonal of a p1 x p2 plane
    (there the spring is a straight one whatever p: every diagonal cell is one design),
    a whole axis, or a count."""
    count = len(cells)
    if count == 1:
        return "no other cell ties: the best cell is unique"
    names = spec.axis_names
    if "p1" in names and "p2" in names:
        i, j = names.index("p1"), names.index("p2")
        p1 = np.asarray(spec.axes[i].values)[cells[:, i]]
        p2 = np.asarray(spec.axes[j].values)[cells[:, j]]
        common = set(spec.axes[i].values) & set(spec.axes[j].values)
        if np.all(np.isclose(p1, p2, rtol=0.0, atol=1e-12)) and len(set(p1.tolist())) == len(common):
            rest = [k for k in range(len(names)) if k not in (i, j)]
            if all(len(set(cells[:, k].tolist())) == 1 for k in rest):
                return f"the whole p1 = p2 diagonal ties ({count} cells: the same straight spring)"
    varying = [k for k in range(len(names)) if len(set(cells[:, k].tolist())) > 1]
    if len(varying) == 1 and count == len(spec.axes[varying[0]].values):
        return f"the whole {names[varying[0]]} axis ties ({count} cells)"
    return f"{count} cells tie"


def _ties(spec: SweepSpec, values: np.ndarray, best: tuple, objective: str) -> dict:
    """The grid cells whose objective is within ``TIE_RTOL`` of the best cell's."""
    best_value = float(values[best])
    tolerance = TIE_RTOL * _tie_scale(spec, objective, best_value)
    with np.errstate(invalid="ignore"):
        cells = np.argwhere(np.abs(values - best_value) <= tolerance)
    listed = [{a.name: a.values[int(i)] for a, i in zip(spec.axes, cell)} for cell in cells[:TIES_LISTED]]
    return {"count": int(len(cells)), "rtol": TIE_RTOL, "tolerance": tolerance,
            "description": _describe_ties(spec, cells), "cells": listed}


def _normalisers(spec: SweepSpec, dataset, excluded: np.ndarray) -> tuple[float, float]:
    """min(cost) (the ranked cost, e* by default) and max(omega) over the cells the index uses (excluded cells left out, as
    in ``index_of``)."""
    cost = np.asarray(ranked_cost(spec, dataset), dtype=float)
    omega = np.asarray(dataset["mobility"].values, dtype=float)
    usable = np.isfinite(cost) & np.isfinite(omega) & ~excluded
    if not usable.any():
        return math.nan, math.nan
    return float(np.min(cost[usable])), float(np.max(omega[usable]))


def _search(goal: _Objective, z0: np.ndarray, best_value: float, xatol: float, fatol: float,
            max_evaluations: int) -> tuple[np.ndarray, dict, bool, str]:
    """Nelder-Mead from the best cell; the result re-checked: a design that is failed,
    excluded by the stability requirement or worse than the best cell is replaced by the
    best cell itself."""
    if not goal.axes:
        return z0, goal.evaluate(z0), True, "no axis to optimise"
    z_best, converged, message = _minimize(goal, z0, xatol, fatol, max_evaluations)
    found = goal.evaluate(z_best)
    if not (math.isfinite(found["value"]) and found["admissible"] and found["value"] <= best_value):
        z_best, found = z0, goal.evaluate(z0)  # never report worse than the best cell
    return z_best, found, converged, message


def refine_optimum(spec: SweepSpec, dataset, objective: str = "performance_index", *,
                   xatol: float = 1e-4, fatol: float = 1e-9, max_evaluations: int = 400,
                   memo: dict | None = None, **constraints) -> OptimumResult:
    """Refine the best cell of a finished sweep with a bounded continuous optimiser.

    ``scipy.optimize.minimize`` (Nelder-Mead with bounds: derivative-free, so failed
    points are simply worse than any gait). Bounds are each axis's range (log axes are
    searched in log space); the index uses the sweep's own min(e*) and max(omega) as its
    normalisers (eq. 19 over the grid), so the refined PI is comparable with the map.

    With the spec's ``require_stable`` (docs/model.md "Stability in design") a design
    whose |eigenvalue| exceeds 1 - ``stability_margin`` (or reaches 1 at margin 0) is
    treated like a failed one: it cannot be the best cell, it takes no part in the
    normalisers, and Nelder-Mead sees it as worse than any admissible design (a penalty
    growing with |eigenvalue|, so the search is pushed back towards stability). The
    design returned is checked again and is never excluded: if the search ends on an
    excluded or worse design, the best cell is returned.

    Parameters
    ----------
    spec : SweepSpec
    dataset : xarray.Dataset
        The sweep's results.
    objective : {"performance_index", "cost_of_locomotion"}
    xatol, fatol : float
        Nelder-Mead tolerances (on the unit box, and on the objective).
    max_evaluations : int
        Most fixed points the optimiser may solve.
    memo : dict, optional
        Filled in here: the fixed points solved, kept by their exact inputs
        (``solve_points``), and the designs packed for the solver, kept by their leg,
        gait, ground and robot settings; refinements of one sweep under other index options
        (``with_options``) that share it solve each design once, since a gait does not
        depend on the index options. Counts (``fixed_points``) are of the designs
        evaluated, whether solved here or before.
    **constraints
        Constraints over the spec's, as for ``optimize``.

    Returns
    -------
    OptimumResult
        Never worse than the best cell; with its eigenvalue, its stability and the grid
        cells that tie with the best (``converged`` is False when there are ties).

    Examples
    --------
    >>> from segslip.sweep import SweepSpec, run_sweep
    >>> spec = SweepSpec.create(axes={"knee_angle": [100.0, 110.0]}, options={"require_stable": True})
    >>> found = refine_optimum(spec, run_sweep(spec, workers=1, progress=False).dataset)  # doctest: +SKIP
    >>> found.stable  # doctest: +SKIP
    True
    """
    _check_objective(objective)
    spec = with_constraints(spec, constraints)
    opts = spec.option_values
    values, excluded = _grid_objective(spec, dataset, objective)
    if not np.any(np.isfinite(values)):
        why = explain(spec, dataset, values, excluded, objective)
        return OptimumResult(objective, {}, None, None, None, {}, None, 0, int(values.size), [], False, why["line"],
                             opts, excluded_cells=int(excluded.sum()), nothing_admissible=why)
    best = np.unravel_index(int(np.nanargmin(values)), values.shape)
    grid_parameters = {a.name: a.values[i] for a, i in zip(spec.axes, best)}
    min_cost, max_omega = _normalisers(spec, dataset, excluded)
    goal = _Objective(spec, best, objective, min_cost, max_omega, memo)
    z_best, found, converged, message = _search(goal, goal.unit(grid_parameters), float(values[best]), xatol,
                                                fatol, max_evaluations)
    ties = _ties(spec, values, best, objective)
    if ties["count"] > 1:
        converged = False
        message = f"{message}; not a unique optimum: {ties['description']}"
    edge = [a.name for a, z in zip(goal.axes, z_best) if z <= 1e-3 or z >= 1.0 - 1e-3]
    eigenvalue = _finite_or_none(found["eigenvalue"])
    report = _constraint_report(spec, dataset, objective, found)
    quantities = optimum_quantities(spec, found, goal._packed(found["point"])[0])
    return OptimumResult(objective, {a.name: found["point"][a.name] for a in goal.axes},
                         _finite_or_none(found["value"]), _finite_or_none(found["cost"]),
                         _finite_or_none(found["omega"]), grid_parameters, _finite_or_none(values[best]),
                         goal.count, int(values.size), edge, converged, message,
                         {**opts, "min_cost_of_grid": min_cost, "max_mobility_of_grid": max_omega},
                         eigenvalue, None if eigenvalue is None else abs(eigenvalue) < 1.0, ties,
                         int(excluded.sum()), None, _finite_or_none(found["max_step_down"]), report, quantities)


def _given_units(spec: SweepSpec, limit, value: float) -> float:
    """A value of a limited quantity in the units its limit was given in."""
    if limit.given_name == limit.name or value is None or not math.isfinite(value):
        return value
    return float(spec.robot.to_si(value, limit.constraint.of.si))


def _constraint_report(spec: SweepSpec, dataset, objective: str, found: dict) -> list[dict]:
    """Each constraint at the refined optimum: its value and slack there, whether it is
    active (the optimum sits on the limit, within ``ACTIVE_RTOL``), and, when the grid's
    best design without it (the other rules kept) breaks it, that design's numbers:
    what relaxing the limit would buy."""
    report = []
    for limit in limits(spec):
        c = limit.constraint
        value = found["limited"][limit.name]
        slack = (limit.value - value) if c.side == "upper" else (value - limit.value)
        entry = {"setting": limit.given_name, "limit": limit.given_value, "quantity": c.quantity,
                 "side": c.side, "value": _finite_or_none(_given_units(spec, limit, value)),
                 "slack": _finite_or_none(_given_units(spec, limit, slack) if limit.given_name == limit.name
                                          else slack * spec.robot.unit(c.of.si)),
                 "active": bool(math.isfinite(slack) and slack <= ACTIVE_RTOL * abs(limit.value)),
                 "without_it": None}
        loose = spec.replace(options={limit.given_name: None})
        others, _ = _grid_objective(loose, dataset, objective)
        if np.any(np.isfinite(others)):
            best = np.unravel_index(int(np.nanargmin(others)), others.shape)
            there = float(c.of.values(dataset)[best])
            if not bool(c.meets(np.array([there]), limit.value)[0]):  # the limit changes the grid's answer
                entry["without_it"] = {"parameters": {a.name: a.values[i] for a, i in zip(spec.axes, best)},
                                       "value": _finite_or_none(others[best]),
                                       "cost": _finite_or_none(np.asarray(ranked_cost(spec, dataset))[best]),
                                       "mobility": _finite_or_none(dataset["mobility"].values[best]),
                                       c.quantity: _finite_or_none(_given_units(spec, limit, there))}
        report.append(entry)
    return report


def optimum_quantities(spec: SweepSpec, found: dict, rows) -> dict:
    """Every quantity of ``QUANTITIES`` at one evaluated design (``_Objective.evaluate``'s
    record), computed by the sweep's routes where the evaluation did not need it: the
    actuated gait (when the ground has a damper), the internal loads (knee legs), the
    steps and the viability. Model units, with ``<name>_si`` beside them under a robot.
    ``rows``: the design packed for the solver (the objective's own, ``_Objective._packed``)."""
    data = found.get("data")
    if not data or int(np.asarray(data["status"])[0]) != 0:
        return {}
    point = found["point"]
    needed = {"max_step_down", "viability_measure"}
    if spec.kind != "straight":
        needed.add("peak_knee_torque")
    if float(point.get("ground_damping_ratio") or 0.0) > 0.0:
        needed.update(ACTUATED_OUTPUTS)
    # what the evaluation computed (a step search without the kernel leaves the viability NaN)
    have = {name for name, values in data.items() if np.isfinite(np.asarray(values, dtype=float)).all()}
    data = design_outputs(spec, point, rows, data, needed - have)
    out: dict = {}
    for name, quantity in QUANTITIES.items():
        try:
            value = _finite_or_none(quantity.values(data)[0])
        except KeyError:  # not defined for this design (no knee, no actuated gait)
            value = None
        out[name] = value
        if spec.robot is not None and quantity.si is not None:
            out[f"{name}_si"] = None if value is None else float(spec.robot.to_si(value, quantity.si))
    return out


def _without_outputs(spec: SweepSpec) -> dict:
    """The options of a sweep that stores no optional output but those the spec's index
    needs (its constraints' and its ranked cost's, which those settings add by
    themselves): every request off, the settings of an output at their defaults, but the
    viability grid's when a constraint reads the viability."""
    keep = {"robustness_heights", "robustness_angles"} if "viability_measure" in spec.outputs else set()
    opts = spec.option_values
    return {name: opts[name] if name in keep else
            False if options.SETTINGS[name].kind == "bool" else options.SETTINGS[name].default
            for name in OUTPUT_SETTINGS}


def optimize(spec: SweepSpec, objective: str = "performance_index", *, workers: int | None = None,
             chunk_size: int | None = None, client=None, progress: bool | None = False,
             **constraints) -> OptimumResult:
    """The bounded continuous optimum of a spec: its grid is swept (the start point and
    the index's normalisers), then the best cell is refined (``refine_optimum``), under
    the spec's ``require_stable`` and ``stability_margin`` (docs/model.md "Stability in
    design").

    The grid is swept without the spec's optional outputs (``OPTIONAL_OUTPUTS``, such
    as ``stable_window_deg``): the optimum needs only the standard ones.

    Parameters
    ----------
    spec : SweepSpec
    objective : {"performance_index", "cost_of_locomotion"}
    workers, chunk_size, client, progress
        As for ``run_sweep``.
    **constraints
        Constraints over the spec's (``segslip.sweep.CONSTRAINTS``: ``max_knee_torque``,
        ``max_knee_torque_nm``, ``min_step_down``, ...; None drops one).

    Returns
    -------
    OptimumResult
        ``fixed_points`` counts the optimiser's fixed points, ``grid_points`` the sweep's;
        ``eigenvalue``, ``stable`` and ``ties`` describe the answer.

    Examples
    --------
    >>> from segslip.sweep import SweepSpec
    >>> spec = SweepSpec.create(axes={"knee_angle": [100.0, 110.0, 120.0]}, options={"require_stable": True})
    >>> found = optimize(spec, workers=1)  # doctest: +SKIP
    >>> found.stable, found.ties["count"]  # doctest: +SKIP
    (True, 1)
    """
    _check_objective(objective)
    spec = with_constraints(spec, constraints)
    grid_spec = spec.replace(options=_without_outputs(spec))
    run = run_sweep(grid_spec, None, workers=workers, chunk_size=chunk_size, client=client, progress=progress)
    return refine_optimum(spec, run.dataset, objective)
