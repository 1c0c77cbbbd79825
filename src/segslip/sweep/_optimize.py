"""The bounded continuous optimiser: the best cell of a sweep, refined by Nelder-Mead
with bounds (docs/model.md "Mobility and performance index", eq. 19)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ._evaluate import point_rows, solve_points
from ._execute import run_sweep
from ._spec import SweepSpec

OBJECTIVES = ("performance_index", "cost_of_locomotion")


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
        The objective, e* and omega there.
    grid_parameters : dict
        The best grid cell.
    grid_value : float or None
        The objective at that cell.
    fixed_points, grid_points : int
        Fixed points the optimiser solved, and the grid's size.
    on_boundary : list of str
        Axes where the optimum sits on the grid's edge.
    converged : bool
        scipy's verdict.
    message : str
        scipy's message.
    options : dict
        Index options and the grid's normalisers.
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

    def __init__(self, spec: SweepSpec, best: tuple, objective: str, min_cost: float, max_omega: float) -> None:
        self.spec, self.best, self.objective = spec, best, objective
        self.min_cost, self.max_omega = min_cost, max_omega
        self.opts = spec.option_values
        self.axes = [a for a in spec.axes if len(a.values) > 1]
        self.logs = [a.scale == "log" for a in self.axes]
        self.lows = np.array([math.log(min(a.values)) if lg else min(a.values) for a, lg in zip(self.axes, self.logs)])
        highs = np.array([math.log(max(a.values)) if lg else max(a.values) for a, lg in zip(self.axes, self.logs)])
        self.span = np.where(highs > self.lows, highs - self.lows, 1.0)
        self.count = 0
        self._cache: dict = {}

    def unit(self, parameters: dict) -> np.ndarray:
        return np.array([((math.log(parameters[a.name]) if lg else parameters[a.name]) - lo) / sp
                         for a, lg, lo, sp in zip(self.axes, self.logs, self.lows, self.span)])

    def point_of(self, z) -> dict:
        raw = self.lows + np.clip(z, 0.0, 1.0) * self.span
        point = self.spec.point(self.best)
        point.update({a.name: (math.exp(v) if lg else float(v)) for a, lg, v in zip(self.axes, self.logs, raw)})
        return point

    def evaluate(self, z) -> dict:
        key = tuple(np.round(np.asarray(z, dtype=float), 15))
        if key not in self._cache:
            point = self.point_of(z)
            rows, speeds, heights, storages = point_rows(self.spec, [point])
            data = solve_points(rows, speeds, heights, np.array([storages[0] == "lost"]), self.opts["omega_at"],
                                self.opts["omega_units"])
            self.count += 1
            cost, omega = float(data["cost_of_locomotion"][0]), float(data["mobility"][0])
            value = cost if self.objective == "cost_of_locomotion" else (
                self.opts["w_omega"] * omega / self.max_omega + self.opts["w_e"] * cost / self.min_cost)
            self._cache[key] = {"value": value, "cost": cost, "omega": omega, "point": point}
        return self._cache[key]

    def scalar(self, z) -> float:
        value = self.evaluate(z)["value"]
        return value if math.isfinite(value) else 1e6  # a failed design is worse than any gait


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


def refine_optimum(spec: SweepSpec, dataset, objective: str = "performance_index", *,
                   xatol: float = 1e-4, fatol: float = 1e-9, max_evaluations: int = 400) -> OptimumResult:
    """Refine the best cell of a finished sweep with a bounded continuous optimiser.

    ``scipy.optimize.minimize`` (Nelder-Mead with bounds: derivative-free, so failed
    points are simply worse than any gait). Bounds are each axis's range (log axes are
    searched in log space); the index uses the sweep's own min(e*) and max(omega) as its
    normalisers (eq. 19 over the grid), so the refined PI is comparable with the map.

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

    Returns
    -------
    OptimumResult
        Never worse than the best cell.
    """
    _check_objective(objective)
    opts = spec.option_values
    values = np.asarray(dataset[objective].values, dtype=float)
    if not np.any(np.isfinite(values)):
        return OptimumResult(objective, {}, None, None, None, {}, None, 0, int(values.size), [], False,
                             "no grid point has a finite objective", opts)
    best = np.unravel_index(int(np.nanargmin(values)), values.shape)
    grid_parameters = {a.name: a.values[i] for a, i in zip(spec.axes, best)}
    usable = np.isfinite(dataset["cost_of_locomotion"].values) & np.isfinite(dataset["mobility"].values)
    min_cost = float(np.min(dataset["cost_of_locomotion"].values[usable])) if usable.any() else math.nan
    max_omega = float(np.max(dataset["mobility"].values[usable])) if usable.any() else math.nan
    goal = _Objective(spec, best, objective, min_cost, max_omega)
    z0 = goal.unit(grid_parameters)
    if not goal.axes:
        z_best, converged, message = z0, True, "no axis to optimise"
        found = goal.evaluate(z0)
    else:
        z_best, converged, message = _minimize(goal, z0, xatol, fatol, max_evaluations)
        found = goal.evaluate(z_best)
        if not (math.isfinite(found["value"]) and found["value"] <= float(values[best])):
            z_best, found = z0, goal.evaluate(z0)  # never report worse than the best cell
    edge = [a.name for a, z in zip(goal.axes, z_best) if z <= 1e-3 or z >= 1.0 - 1e-3]
    return OptimumResult(objective, {a.name: found["point"][a.name] for a in goal.axes},
                         _finite_or_none(found["value"]), _finite_or_none(found["cost"]),
                         _finite_or_none(found["omega"]), grid_parameters, _finite_or_none(values[best]),
                         goal.count, int(values.size), edge, converged, message,
                         {**opts, "min_cost_of_grid": min_cost, "max_mobility_of_grid": max_omega})


def optimize(spec: SweepSpec, objective: str = "performance_index", *, workers: int | None = None,
             chunk_size: int | None = None, client=None, progress: bool | None = False) -> OptimumResult:
    """The bounded continuous optimum of a spec: its grid is swept (the start point and
    the index's normalisers), then the best cell is refined (``refine_optimum``).

    Parameters
    ----------
    spec : SweepSpec
    objective : {"performance_index", "cost_of_locomotion"}
    workers, chunk_size, client, progress
        As for ``run_sweep``.

    Returns
    -------
    OptimumResult
        ``fixed_points`` counts the optimiser's fixed points, ``grid_points`` the sweep's.
    """
    _check_objective(objective)
    run = run_sweep(spec, None, workers=workers, chunk_size=chunk_size, client=client, progress=progress)
    return refine_optimum(spec, run.dataset, objective)
