"""The trade-off front (docs/model.md "Constraints in design"): the designs of a sweep
that no other admissible design beats in every objective at once, instead of the one
answer a weighting of eq. 19 gives.

The objectives are quantities of ``_constraints.QUANTITIES`` under short names
(``OBJECTIVES``: ``cost`` is the ranked cost, e* or the actuated cost). A design is
admissible as for the index (``require_stable``, the constraints); the front is found
exactly over the grid's admissible cells (``non_dominated``), and can be refined by a
multi-objective optimiser (pymoo's NSGA-II, the ``design`` extra) seeded with it.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from ..model import Robot
from ..model.units import SI_UNITS
from ._constraints import QUANTITIES, limits, require_outputs, with_constraints
from ._pareto import non_dominated, quantity_row
from ._evaluate import admissible, index_of, point_rows, ranked_cost, solve_points
from ._spec import Axis, SweepSpec

#: objective name -> the quantity it is (``cost``: the ranked cost, resolved per spec)
OBJECTIVES: dict[str, str] = {
    "cost": "cost_of_locomotion",
    "mobility": "mobility",
    "knee_torque": "peak_knee_torque",
    "leg_force": "peak_force",
    "mean_power": "mean_power",
    "robustness": "max_step_down",
    "viability": "viability_measure",
    "actuated_cost": "actuated_cost",
    "actuator_power": "actuator_peak_power",
}
#: the objectives of ``segslip front`` and the study without ``--objectives``
DEFAULT_OBJECTIVES = ("cost", "mobility", "knee_torque")
#: the sweep option that stores what each optional quantity needs
_ADDS = {"peak_knee_torque": {"internal_loads": True}, "max_step_down": {"robustness": True},
         "viability_measure": {"robustness": True}, "actuated_cost": {"actuated": True},
         "actuator_peak_power": {"actuated": True}}


def check_objectives(objectives: str | Sequence[str], typed: str = "objectives") -> tuple[str, ...]:
    """The objectives as a tuple of names (a comma-separated string is split), each
    known, at least two and none twice; a ValueError naming ``typed`` otherwise.

    Examples
    --------
    >>> check_objectives("cost,mobility")
    ('cost', 'mobility')
    >>> check_objectives("cost,speed")
    Traceback (most recent call last):
        ...
    ValueError: objectives: unknown objective 'speed' (valid: cost, mobility, knee_torque, leg_force, mean_power, robustness, viability, actuated_cost, actuator_power)
    """
    names = tuple(n.strip() for n in objectives.split(",")) if isinstance(objectives, str) else tuple(objectives)
    for name in names:
        if name not in OBJECTIVES:
            raise ValueError(f"{typed}: unknown objective {name!r} (valid: {', '.join(OBJECTIVES)})")
    if len(names) < 2:
        raise ValueError(f"{typed}: a front needs at least two objectives, got {', '.join(names) or 'none'}")
    if len(set(names)) != len(names):
        raise ValueError(f"{typed}: an objective is given twice: {', '.join(names)}")
    return names


def quantity_of(spec: SweepSpec, objective: str) -> str:
    """The quantity an objective is for this spec (``cost``: ``actuated_cost`` under
    ``cost = "actuated"``)."""
    if objective == "cost" and spec.option_values.get("cost") == "actuated":
        return "actuated_cost"
    return OBJECTIVES[objective]


def front_spec(spec: SweepSpec, objectives: Sequence[str]) -> SweepSpec:
    """``spec`` with the optional outputs its objectives need switched on (so a sweep of
    it stores them)."""
    extra: dict[str, Any] = {}
    for objective in objectives:
        extra.update(_ADDS.get(quantity_of(spec, objective), {}))
    return spec.replace(options=extra) if extra else spec


@dataclass
class Front:
    """The trade-off front of a sweep.

    Parameters
    ----------
    objectives : tuple of str
        The objectives (``OBJECTIVES`` names), in order.
    quantities : tuple of str
        The quantity each is (``QUANTITIES`` names).
    better : tuple of str
        ``lower`` or ``higher`` per objective.
    rows : list of dict
        The front's designs: ``source`` (``grid`` or ``refined``), the axis values, each
        objective's quantity (model units, and ``<quantity>_si`` with a robot), the
        performance index of the grid (grid rows), ``eigenvalue`` and ``status``.
    recommended : dict or None
        The grid's best cell by the spec's performance index among the admissible
        designs (the design ``segslip optimize`` starts from), its quantities, and
        whether it is on the front.
    straight : dict or None
        The straight leg of the same stiffness, gait and ground (a reference point):
        its quantities (mobility and knee torque are undefined: no knee).
    cells, admissible_cells : int
        Grid cells, and those admissible with every objective finite.
    options : dict
        The spec's options and constraints that made it.
    units : dict
        Quantity -> its unit (model units, and ``<quantity>_si`` -> SI unit).
    grid : dict
        Axis name -> values, and per objective the values of every admissible cell
        (for the figure's cloud).
    refined : dict or None
        With refinement: the optimiser, its settings and evaluations.
    nothing_admissible : str or None
        When no design is admissible with every objective defined: why, in one line
        (the cells each rule excluded, the best value reached, what to change).
    """

    objectives: tuple[str, ...]
    quantities: tuple[str, ...]
    better: tuple[str, ...]
    rows: list
    recommended: dict | None
    straight: dict | None
    cells: int
    admissible_cells: int
    options: dict
    units: dict
    grid: dict = field(default_factory=dict)
    refined: dict | None = None
    nothing_admissible: str | None = None

    def to_dict(self) -> dict:
        """Everything but the grid's cloud, as plain JSON-ready data."""
        return {"objectives": list(self.objectives), "quantities": list(self.quantities),
                "better": list(self.better), "front": self.rows, "recommended": self.recommended,
                "straight": self.straight, "cells": self.cells, "admissible_cells": self.admissible_cells,
                "options": self.options, "units": self.units, "refined": self.refined,
                "nothing_admissible": self.nothing_admissible}

    def columns(self) -> list[str]:
        """The table's columns, in order."""
        names: list[str] = []
        for row in self.rows:
            names.extend(key for key in row if key not in names)
        return names

    def write_csv(self, path) -> None:
        """The front as CSV (one row per design, ``columns()``), empty cells for None."""
        import csv

        with open(path, "w", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=self.columns())
            writer.writeheader()
            for row in self.rows:
                writer.writerow({k: "" if v is None else v for k, v in row.items()})

    def write_json(self, path) -> None:
        """``to_dict()`` as JSON."""
        with open(path, "w") as handle:
            json.dump(self.to_dict(), handle, indent=1, default=_plain)
            handle.write("\n")


def _plain(value):
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    raise TypeError(f"not JSON: {value!r}")


def _finite_or_none(value) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def _units(spec: SweepSpec, quantities: Sequence[str]) -> dict:
    out = {}
    for name in quantities:
        out[name] = QUANTITIES[name].unit
        if spec.robot is not None and QUANTITIES[name].si is not None:
            out[f"{name}_si"] = SI_UNITS[QUANTITIES[name].si]
    return out


def _straight_reference(spec: SweepSpec, quantities: Sequence[str], point: Mapping[str, Any]) -> dict | None:
    """The straight leg at the same stiffness, damping, gait and ground as ``point``,
    solved by the sweep's own route: its quantities (those it has)."""
    if spec.kind == "straight":
        return None
    straight = SweepSpec.create("straight", fixed={k: v for k, v in point.items()
                                                    if k in ("stiffness", "damping_ratio", "speed", "height",
                                                             "ground_stiffness_ratio", "ground_damping_ratio",
                                                             "ground_storage") and v is not None},
                                options={k: v for k, v in spec.option_values.items()
                                         if k in ("cost", "actuator", "regeneration_efficiency", "thrust_time")})
    rows, speeds, heights, storages = point_rows(straight, [straight.point(())])
    opts = straight.option_values
    data = solve_points(rows, speeds, heights, np.array([s == "lost" for s in storages]), opts["omega_at"],
                        opts["omega_units"])
    if int(data["status"][0]) != 0:
        return {"status": "no gait"}
    from ._optimize import design_outputs

    no_knee = {"mobility", "peak_knee_torque"}  # a straight leg has neither
    needed = {name for q in quantities if q not in no_knee for name in QUANTITIES[q].needs}
    data = design_outputs(straight, straight.point(()), rows, data, needed)
    values = {name: None if name in no_knee else float(QUANTITIES[name].values(data)[0]) for name in quantities}
    return {"leg": "straight", **quantity_row(spec, quantities, values)}


def pareto_front(source, objectives: str | Sequence[str] = DEFAULT_OBJECTIVES, *, workers: int | None = None,
                 refine: bool = False, population: int = 24, generations: int = 8, seed: int = 0,
                 progress: bool | None = False, **constraints) -> Front:
    """The trade-off front of a sweep: its admissible designs that no other admissible
    design beats in every objective.

    Parameters
    ----------
    source : SweepSpec or xarray.Dataset or path-like
        A spec (swept here, in memory, with the outputs its objectives need), a sweep's
        dataset (``run_sweep(...).dataset``, ``open_store``), or a store's path.
    objectives : str or sequence of str
        ``OBJECTIVES`` names (a comma-separated string is split); at least two.
    workers : int, optional
        Processes for the sweep of a spec.
    refine : bool
        Also refine the front with pymoo's NSGA-II (the ``design`` extra) over the axes'
        box, seeded with the grid's front: each design evaluated by the sweep's own
        route, the constraints as inequality constraints.
    population, generations, seed : int
        NSGA-II's population, generations and random seed (with ``refine``).
    progress : bool, optional
        The sweep's progress bar.
    **constraints
        Constraints over the spec's (``segslip.sweep.CONSTRAINTS``).

    Returns
    -------
    Front

    Raises
    ------
    ValueError
        An unknown objective, fewer than two, an objective or a constraint on an output
        a dataset does not hold (naming the sweep option that stores it).

    Examples
    --------
    >>> from segslip.sweep import SweepSpec
    >>> spec = SweepSpec.create(axes={"segment_ratio": [0.8, 1.2], "knee_angle": [100.0, 130.0]})
    >>> front = pareto_front(spec, "cost,mobility", workers=1)  # doctest: +SKIP
    >>> len(front.rows) >= 1  # doctest: +SKIP
    True
    """
    objectives = check_objectives(objectives)
    if isinstance(source, SweepSpec):
        from ._execute import run_sweep

        spec = with_constraints(front_spec(source, objectives), constraints)
        dataset = run_sweep(spec, None, workers=workers, progress=progress).dataset
    else:
        if not hasattr(source, "data_vars"):
            from ._read import open_store

            source = open_store(source)
        dataset = source
        spec = with_constraints(spec_of(dataset), constraints)
    return front_of(spec, dataset, objectives, refine=refine, population=population, generations=generations,
                    seed=seed)


def front_of(spec: SweepSpec, dataset, objectives: Sequence[str], *, refine: bool = False, population: int = 24,
             generations: int = 8, seed: int = 0) -> Front:
    """The front of a swept ``dataset`` of ``spec`` (``pareto_front`` without the sweep)."""
    objectives = check_objectives(objectives)
    quantities = tuple(quantity_of(spec, name) for name in objectives)
    names = set(dataset.data_vars)
    for objective, quantity in zip(objectives, quantities):
        missing = QUANTITIES[quantity].missing(names)
        if missing:
            raise ValueError(f"objective {objective!r} is {quantity}, which the store does not hold (no "
                             f"{', '.join(missing)}): run the sweep with [options] {QUANTITIES[quantity].added_by}")
    require_outputs(spec, names)
    better = tuple(QUANTITIES[q].better for q in quantities)
    values = np.stack([QUANTITIES[q].values(dataset).ravel() for q in quantities], axis=1)
    keep = admissible(spec, dataset).ravel() & np.all(np.isfinite(values), axis=1)
    signs = np.array([1.0 if b == "lower" else -1.0 for b in better])
    cells = np.flatnonzero(keep)
    on_front = cells[non_dominated(values[cells] * signs)]
    shape = spec.shape
    index = index_of(spec, np.asarray(ranked_cost(spec, dataset)), dataset["mobility"].values, dataset).ravel()
    eigenvalue = np.asarray(dataset["eigenvalue"].values, dtype=float).ravel()
    rows = []
    for flat in on_front:
        cell = np.unravel_index(int(flat), shape) if shape else ()
        point = {a.name: a.values[int(i)] for a, i in zip(spec.axes, cell)}
        rows.append({"source": "grid", **point,
                     **quantity_row(spec, quantities, dict(zip(quantities, values[flat]))),
                     "performance_index": _finite_or_none(index[flat]),
                     "eigenvalue": _finite_or_none(eigenvalue[flat])})
    rows.sort(key=lambda row: tuple(row[q] * s for q, s in zip(quantities, signs)))
    recommended, best = None, None
    if np.any(np.isfinite(index)):
        best = int(np.nanargmin(index))
        cell = np.unravel_index(best, shape) if shape else ()
        recommended = {**{a.name: a.values[int(i)] for a, i in zip(spec.axes, cell)},
                       **quantity_row(spec, quantities, dict(zip(quantities, values[best]))),
                       "performance_index": _finite_or_none(index[best]), "on_front": bool(best in set(on_front))}
    # the straight leg at the recommended design's stiffness, damping, gait and ground
    anchor = best if best is not None else (int(cells[0]) if len(cells) else 0)
    reference_point = spec.point(np.unravel_index(anchor, shape) if shape else ())
    front = Front(objectives, quantities, better, rows, recommended,
                  _straight_reference(spec, quantities, reference_point), int(np.prod(shape, dtype=np.int64)),
                  int(len(cells)), {**spec.option_values, "constraints": [limit.words() for limit in limits(spec)]},
                  _units(spec, quantities),
                  {"axes": {a.name: list(a.values) for a in spec.axes},
                   "admissible": {q: values[cells, k].tolist() for k, q in enumerate(quantities)}})
    if not len(cells):
        front.nothing_admissible = _why_empty(spec, dataset, objectives, quantities, values)
    elif refine:
        from ._refine_front import refine_front

        refine_front(spec, front, population=population, generations=generations, seed=seed)
    return front


def _why_empty(spec: SweepSpec, dataset, objectives, quantities, values: np.ndarray) -> str:
    """The line when no cell is admissible with every objective defined: an objective
    undefined wherever there is a gait, or the requirements' reasons (``_nothing``)."""
    from ._nothing import explain

    status = np.asarray(dataset["status"].values)
    with_gait = status == 0
    for k, (objective, quantity) in enumerate(zip(objectives, quantities)):
        if with_gait.any() and not np.isfinite(values[with_gait.ravel(), k]).any():
            hint = "; a straight leg has no knee" if spec.kind == "straight" and quantity in (
                "mobility", "peak_knee_torque") else ""
            return (f"nothing admissible: {int(with_gait.sum()):,} of {status.size:,} cells have a gait but "
                    f"objective {objective!r} ({quantity}) is undefined on every one{hint}")
    keep = admissible(spec, dataset)
    return explain(spec, dataset, np.full(status.shape, np.nan), ~keep & with_gait, "performance_index")["line"]


def spec_of(dataset) -> SweepSpec:
    """The spec of a sweep's dataset, rebuilt from its recorded canonical form (the
    ``spec`` attribute): the same leg, fixed values, axes, options and robot (a gait
    given in SI comes back in the model's units, the values it was swept at)."""
    try:
        record = json.loads(dataset.attrs["spec"])
    except (KeyError, TypeError, ValueError):
        raise ValueError("the dataset is not a segslip sweep's (no recorded spec)") from None
    robot = Robot(**record["robot"]) if record.get("robot") else None
    # the canonical JSON sorts its keys: the axes' order is the dataset's dimensions'
    order = list(dataset["status"].dims) if "status" in dataset.data_vars else list(record["axes"])
    axes = [Axis(name, tuple(record["axes"][name]["values"]), record["axes"][name]["scale"]) for name in order]
    fixed = {k: v for k, v in record["fixed"].items() if v is not None}
    if robot is not None:
        fixed.pop("stiffness", None)  # the robot's r
    return SweepSpec.create(record["kind"], fixed=fixed, axes=axes, options=record["options"], robot=robot)
