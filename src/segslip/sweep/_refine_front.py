"""Refining a grid's trade-off front with a multi-objective optimiser: pymoo's NSGA-II
(the ``design`` extra), over the unit box of the swept axes (log axes in log space, as
the single-objective optimiser searches), seeded with the grid's front.

Each design is evaluated by the sweep's own route (``_optimize._Objective`` and
``design_outputs``: the same packing, solver and optional outputs as a cell), so a refined
design and a grid cell are judged alike; the constraints are pymoo's inequality
constraints (each limit's relative shortfall, and |eigenvalue| - (1 - margin) under
``require_stable``), so the optimiser keeps to admissible designs. The refined designs
that no other design (grid or refined) dominates join the front as ``refined`` rows.
"""

from __future__ import annotations

import math

import numpy as np

from ._constraints import QUANTITIES, limits
from ._pareto import non_dominated, quantity_row

#: what a design without a gait scores in every objective: worse than any gait (NSGA-II
#: needs a number; such a design also breaks every constraint)
_FAILED = 1e6


def _pymoo():
    try:
        from pymoo.algorithms.moo.nsga2 import NSGA2
        from pymoo.core.problem import ElementwiseProblem
        from pymoo.optimize import minimize
    except ImportError:
        raise ValueError("refining the front needs pymoo: pip install 'segslip[design]' (or pip install pymoo)") \
            from None
    return NSGA2, ElementwiseProblem, minimize


def refine_front(spec, front, *, population: int = 24, generations: int = 8, seed: int = 0) -> None:
    """Add NSGA-II's non-dominated designs to ``front`` (in place; see the module).

    Parameters
    ----------
    spec : SweepSpec
    front : Front
        The grid's front (``front_of``).
    population, generations, seed : int
        NSGA-II's settings.
    """
    from ._optimize import _Objective, design_outputs

    if population < 4 or generations < 1:
        raise ValueError(f"population must be >= 4 and generations >= 1, got {population} and {generations}")
    axes = [a for a in spec.axes if len(a.values) > 1]
    if not axes or not front.rows:
        front.refined = {"optimizer": "none", "reason": "no axis to search" if not axes else "no admissible design"}
        return
    NSGA2, ElementwiseProblem, minimize = _pymoo()
    first = {a.name: front.rows[0][a.name] for a in spec.axes}
    best = tuple(a.values.index(first[a.name]) for a in spec.axes)
    goal = _Objective(spec, best, "cost_of_locomotion", 1.0, 1.0)
    quantities, better = front.quantities, front.better
    signs = np.array([1.0 if b == "lower" else -1.0 for b in better])
    needed = {name for q in quantities for name in QUANTITIES[q].needs}
    given = limits(spec)
    opts = spec.option_values
    margin = float(opts["stability_margin"])
    records: list[dict] = []

    def measure(z) -> tuple[np.ndarray, np.ndarray, dict]:
        found = goal.evaluate(z)
        data = found["data"]
        ok = int(np.asarray(data["status"])[0]) == 0
        if ok and needed - set(data):  # the objectives' outputs the constraints did not need
            data = design_outputs(spec, found["point"], goal._packed(found["point"])[0], data, needed - set(data))
        values = np.array([float(QUANTITIES[q].values(data)[0]) if ok else math.nan for q in quantities])
        shortfalls = [c.constraint.shortfall(found["limited"][c.name], c.value) for c in given]
        if opts["require_stable"]:
            size = abs(found["eigenvalue"]) if math.isfinite(found["eigenvalue"]) else 2.0
            shortfalls.append(size - (1.0 - margin) + (1e-12 if margin == 0.0 else 0.0))
        record = {"point": found["point"], "values": values, "admissible": found["admissible"] and ok
                  and bool(np.all(np.isfinite(values))), "eigenvalue": found["eigenvalue"]}
        records.append(record)
        scores = np.where(np.isfinite(values), values * signs, _FAILED)
        return scores, np.array(shortfalls, dtype=float), record

    class Problem(ElementwiseProblem):
        def __init__(self):
            super().__init__(n_var=len(axes), n_obj=len(quantities), n_ieq_constr=max(len(given) +
                             int(bool(opts["require_stable"])), 1), xl=0.0, xu=1.0)

        def _evaluate(self, x, out, *args, **kwargs):
            scores, shortfalls, _ = measure(x)
            out["F"] = scores
            out["G"] = shortfalls if len(shortfalls) else np.array([-1.0])

    seeds = np.array([goal.unit({a.name: row[a.name] for a in axes}) for row in front.rows])
    if len(seeds) > population:  # an even spread along the first objective
        seeds = seeds[np.linspace(0, len(seeds) - 1, population).round().astype(int)]
    if len(seeds) < population:
        rng = np.random.default_rng(seed)
        seeds = np.vstack([seeds, rng.uniform(0.0, 1.0, (population - len(seeds), len(axes)))])
    minimize(Problem(), NSGA2(pop_size=population, sampling=seeds), ("n_gen", generations), seed=seed,
             verbose=False)
    refined = [r for r in records if r["admissible"]]
    grid_values = np.array([[row[q] for q in quantities] for row in front.rows], dtype=float)
    new_values = np.array([r["values"] for r in refined], dtype=float).reshape(-1, len(quantities))
    together = np.vstack([grid_values, new_values]) * signs
    keep = non_dominated(together) if len(together) else np.zeros(0, dtype=bool)
    front.rows = [row for row, kept in zip(front.rows, keep[:len(front.rows)]) if kept]
    seen = set()
    for record, kept in zip(refined, keep[len(grid_values):]):
        key = tuple(np.round(record["values"], 12))
        if not kept or key in seen:
            continue
        seen.add(key)
        front.rows.append({"source": "refined", **{a.name: record["point"][a.name] for a in spec.axes},
                           **quantity_row(spec, quantities, dict(zip(quantities, record["values"]))),
                           "performance_index": None, "eigenvalue": record["eigenvalue"]})
    front.rows.sort(key=lambda row: tuple(row[q] * s for q, s in zip(quantities, signs)))
    front.refined = {"optimizer": "pymoo NSGA-II", "population": population, "generations": generations,
                     "seed": seed, "evaluations": len(records), "admissible_evaluations": len(refined),
                     "refined_on_front": sum(1 for row in front.rows if row["source"] == "refined"),
                     "grid_on_front": sum(1 for row in front.rows if row["source"] == "grid")}
