"""Why no design of a sweep is admissible, and what would make one so.

When every cell fails or is excluded by ``require_stable`` (docs/model.md "Stability in
design") or a constraint ("Constraints in design"), the optimiser has no answer; this
module says why in one line: how many cells each rule excluded, the best value reached
(the design closest to self-stable and its |eigenvalue|, or each limit's best value
among the designs meeting the other rules), and which setting to change. The advice is
measured, not guessed: the closest design's gait is solved again along the apex speed
and along the apex height (the spec's other values fixed) with the sweep's own solver
(``point_rows`` and ``solve_points``, so the same root as the map), and the nearest
admissible value on each side is found by bisection.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..model import Status
from ..model.units import SI_UNITS
from ._constraints import limits
from ._evaluate import point_rows, solve_points, stable_enough
from ._outputs import status_counts

#: the apex speed and height probed around the spec's: factors of the given value,
#: geometric (self-stability of the running gait sets in over speeds of a few times the
#: walking range and apex heights a few tens of percent either side of the leg length)
SPEED_FACTORS = np.geomspace(0.25, 4.0, 41)
HEIGHT_FACTORS = np.geomspace(0.7, 1.5, 41)
#: bisection steps on a boundary: each halves the bracket, so 12 steps narrow a 7 %
#: (speed) or 2 % (height) probe step to below 0.002 % of the value
BISECTION_STEPS = 12


def _eigen_sizes(spec, point: dict, name: str, values: np.ndarray) -> np.ndarray:
    """|eigenvalue| of one design's gait at each value of ``name`` (speed or height),
    NaN where it has no gait."""
    points = [{**point, name: float(v)} for v in values]
    rows, speeds, heights, storages = point_rows(spec, points)
    opts = spec.option_values
    data = solve_points(rows, speeds, heights, np.array([s == "lost" for s in storages]), opts["omega_at"],
                        opts["omega_units"])
    return np.abs(np.asarray(data["eigenvalue"], dtype=float))


def _admitted(spec, sizes: np.ndarray) -> np.ndarray:
    """The stability rule alone (the constraints are judged apart: ``_explain_limits``);
    every design with a gait without ``require_stable``."""
    sizes = np.asarray(sizes, dtype=float)
    rule = stable_enough(spec, sizes) if spec.option_values["require_stable"] else True
    return rule & np.isfinite(sizes)


def _boundary(spec, point: dict, name: str, inside: float, outside: float) -> float:
    """The admissible end of [inside, outside] located by bisection (``inside`` admitted,
    ``outside`` not)."""
    for _ in range(BISECTION_STEPS):
        middle = 0.5 * (inside + outside)
        if _admitted(spec, _eigen_sizes(spec, point, name, np.array([middle])))[0]:
            inside = middle
        else:
            outside = middle
    return inside


def _probe(spec, point: dict, name: str, factors: np.ndarray) -> dict | None:
    """The admissible interval of ``name`` nearest the given value, along the probe, or
    None when none is admitted. ``low``/``high`` are None where the interval reaches the
    probe's end (it may go further)."""
    given = float(point[name])
    values = given * factors
    ok = _admitted(spec, _eigen_sizes(spec, point, name, values))
    if not ok.any():
        return None
    start = int(np.argmin(np.abs(values - given) + np.where(ok, 0.0, np.inf)))
    first, last = start, start
    while first > 0 and ok[first - 1]:
        first -= 1
    while last < len(values) - 1 and ok[last + 1]:
        last += 1
    low = None if first == 0 else _boundary(spec, point, name, values[first], values[first - 1])
    high = None if last == len(values) - 1 else _boundary(spec, point, name, values[last], values[last + 1])
    return {"setting": name, "given": given, "low": low, "high": high,
            "probed": [float(values[0]), float(values[-1])]}


def _si(spec, name: str, value: float | None) -> tuple[str, float | None, str]:
    """A gait value as the spec's user gave it: m/s and m with a robot."""
    robot = spec.robot
    if robot is None or value is None:
        unit = "sqrt(g l0)" if name == "speed" else "l0"
        return name, value, unit
    if name == "speed":
        return "speed_mps", robot.to_si(value, "speed"), "m/s"
    return "height_m", robot.to_si(value, "length"), "m"


def _interval_words(spec, found: dict, other: dict) -> str:
    """e.g. "at speed_mps >= 3.07 m/s (height_m 0.4725 m)"."""
    setting, low, unit = _si(spec, found["setting"], found["low"])
    _, high, _ = _si(spec, found["setting"], found["high"])
    _, given, _ = _si(spec, found["setting"], found["given"])
    if low is not None and high is not None:
        span = f"{setting} {low:.4g} to {high:.4g} {unit}"
    elif low is not None:
        span = f"{setting} >= {low:.4g} {unit}"
    elif high is not None:
        span = f"{setting} <= {high:.4g} {unit}"
    else:
        span = f"every {setting} probed ({given:.4g} {unit} and around)"
    other_setting, other_value, other_unit = _si(spec, other["setting"], other["given"])
    return f"at {span} ({other_setting} {other_value:.4g} {other_unit})"


def _advice(spec, point: dict) -> tuple[list[dict], str]:
    """(probes, words): where the design ``point`` becomes admissible along speed and
    along height, each with the other fixed. An axis the spec sweeps is not probed."""
    probes, words = [], []
    for name, other, factors in (("speed", "height", SPEED_FACTORS), ("height", "speed", HEIGHT_FACTORS)):
        if name in spec.axis_names:
            continue
        found = _probe(spec, point, name, factors)
        if found is None:
            lo, hi = (_si(spec, name, float(point[name]) * f)[1] for f in (factors[0], factors[-1]))
            setting, _, unit = _si(spec, name, 1.0)
            words.append(f"at no {setting} from {lo:.4g} to {hi:.4g} {unit}")
            continue
        probes.append(found)
        words.append(_interval_words(spec, found, {"setting": other, "given": float(point[other])}))
    return probes, " or ".join(words)


def _why_not_finite(spec, dataset, status: np.ndarray, objective: str) -> str:
    """Which input of the objective is missing where the gaits are (the index needs e*
    and the mobility, and a straight leg has no knee, so no mobility)."""
    ok = status == Status.OK.code
    inputs = ("cost_of_locomotion",) if objective == "cost_of_locomotion" else ("cost_of_locomotion", "mobility")
    missing = [name for name in inputs if name in dataset.data_vars
               and not np.isfinite(np.asarray(dataset[name].values, dtype=float)[ok]).any()]
    if not missing:
        return ""
    hint = ("; a straight leg has no knee, so no mobility: optimise --objective cost_of_locomotion"
            if "mobility" in missing and spec.kind == "straight" else "")
    return f" ({' and '.join(missing)} undefined on every gait){hint}"


def _quantity_words(spec, limit, value: float) -> str:
    """A value of a limited quantity as the user gave its limit: in the model's unit, and
    in SI beside it with a robot (SI first when the limit was given in SI)."""
    quantity = limit.constraint.of
    own = f"{value:.4g}{' ' + quantity.unit if quantity.unit else ''}"
    if spec.robot is None or quantity.si is None:
        return own
    si = f"{spec.robot.to_si(value, quantity.si):.4g} {SI_UNITS[quantity.si]}"
    return f"{si} ({own})" if limit.given_name != limit.name else f"{own} ({si})"


def _limit_words(spec, limit) -> str:
    """e.g. ``min_step_down = 2 l0 (1 m)`` or ``max_knee_torque_nm = 40 N m (0.4077 m g l0)``."""
    return f"{limit.given_name} = {_quantity_words(spec, limit, limit.value)}"


def _explain_limits(spec, dataset, found: dict, status: np.ndarray, with_gait: int,
                    failures: str) -> dict[str, Any]:
    """The line when the constraints exclude every design the stability rule (if any)
    admits: the cells each rule excludes, and for each limit the best value of its
    quantity among the designs that meet every other rule (or, when no design meets the
    others, among the self-stable ones), where, and the limit that would admit it."""
    opts = spec.option_values
    ok = status == Status.OK.code
    stable = ok.copy()
    if opts["require_stable"]:
        stable &= _stability_rule(spec, dataset)
    given = limits(spec)
    values = {limit.name: limit.constraint.of.values(dataset) for limit in given}
    meets = {limit.name: limit.constraint.meets(values[limit.name], limit.value) for limit in given}
    found["excluded_by"] = {"require_stable": int((ok & ~stable).sum()),
                            **{limit.name: int((stable & ~meets[limit.name]).sum()) for limit in given}}
    clauses, found["limits"] = [], []
    for limit in given:
        others = stable.copy()
        for other in given:
            if other.name != limit.name:
                others &= meets[other.name]
        pool, among = (others, "of a design meeting the other rules") if others.any() and len(given) > 1 else (
            stable, "of a self-stable design" if opts["require_stable"] else "of any design")
        if not pool.any():
            continue
        upper = limit.constraint.side == "upper"
        score = np.where(pool & np.isfinite(values[limit.name]), values[limit.name], np.inf if upper else -np.inf)
        flat = int(np.argmin(score) if upper else np.argmax(score))
        index = np.unravel_index(flat, score.shape)
        best = float(values[limit.name][index])
        if not np.isfinite(best):
            continue
        cell = {a.name: a.values[int(i)] for a, i in zip(spec.axes, index)}
        quantity = limit.constraint.quantity
        found["limits"].append({"setting": limit.given_name, "quantity": quantity, "best": best,
                                "parameters": cell, "among": among})
        where = ", ".join(f"{k}={v:.4g}" for k, v in cell.items()) or "the one design"
        move = "raise" if upper else "lower"
        bound = "at least" if upper else "at most"
        clauses.append(f"the {'lowest' if upper else 'largest'} {quantity} {among} is "
                       f"{_quantity_words(spec, limit, best)}, at {where}: {move} {limit.given_name} to {bound} that")
    if found["limits"]:
        first = found["limits"][0]
        found["closest"] = {"parameters": first["parameters"], first["quantity"]: first["best"]}
    counts = ", ".join(f"{found['excluded_by'][limit.name]:,} by {_limit_words(spec, limit)}" for limit in given)
    stability = f", {found['excluded_by']['require_stable']:,} by require_stable" if opts["require_stable"] else ""
    not_gait = f" ({status.size - with_gait:,} without a gait: {failures})" if failures else ""
    found["line"] = (f"nothing admissible: all {with_gait:,} cells with a gait of {status.size:,} are excluded"
                     f"{not_gait}: {counts}{stability}; {'; '.join(clauses) or 'no design has the numbers'}; "
                     "or change the gait or the axes' ranges")
    return found


def _stability_rule(spec, dataset) -> np.ndarray:
    """The stability rule alone over a dataset (every design without ``require_stable``)."""
    sizes = np.asarray(dataset["eigenvalue"].values if hasattr(dataset["eigenvalue"], "values")
                       else dataset["eigenvalue"], dtype=float)
    return _admitted(spec, sizes)


def explain(spec, dataset, values: np.ndarray, excluded: np.ndarray, objective: str) -> dict[str, Any]:
    """Why no cell of a sweep is admissible, as data and as one line.

    Parameters
    ----------
    spec : SweepSpec
    dataset : xarray.Dataset
        The sweep's results (``status``, and ``eigenvalue`` under ``require_stable``).
    values : numpy.ndarray
        The objective per cell (NaN where failed or excluded).
    excluded : numpy.ndarray of bool
        Cells with a gait that the stability requirement excluded.
    objective : str

    Returns
    -------
    dict
        ``cells``, ``with_gait``, ``failed`` (status name -> count), ``excluded``
        (by the requirements), ``closest`` (the design nearest to admissible: its axis
        values and |eigenvalue|, or with a constraint the one nearest its limit, or
        None), ``advice`` (the probes: setting, given value, admissible ``low``/``high``),
        ``excluded_by`` (with constraints: cells per rule), ``limits`` (with constraints:
        each limit's best value reached, where, and among which designs) and ``line``
        (all of it in words).
    """
    opts = spec.option_values
    status = np.asarray(dataset["status"].values)
    counts = status_counts(status)
    with_gait = int(counts.get("ok", 0))
    failed = {name: n for name, n in counts.items() if name != "ok"}
    found: dict[str, Any] = {"cells": int(status.size), "with_gait": with_gait, "failed": failed,
                             "excluded": int(excluded.sum()), "closest": None, "advice": []}
    failures = ", ".join(f"{n:,} {name}" for name, n in sorted(failed.items(), key=lambda item: -item[1]))
    if with_gait == 0:
        found["line"] = (f"nothing admissible: none of the {status.size:,} cells has a gait ({failures}); change "
                         "the gait (speed, height) or the axes' ranges")
        return found
    if not excluded.any():
        found["line"] = (f"nothing admissible: {with_gait:,} of {status.size:,} cells have a gait but no finite "
                         f"{objective}{_why_not_finite(spec, dataset, status, objective)}")
        return found
    if limits(spec):
        eigen_ok = np.ones(status.shape, dtype=bool) if not opts["require_stable"] else _stability_rule(spec, dataset)
        if np.any(eigen_ok & (status == Status.OK.code)):  # the limits are what exclude the stable designs
            return _explain_limits(spec, dataset, found, status, with_gait, failures)
    margin = float(opts["stability_margin"])
    rule = "|eigenvalue| < 1" if margin == 0.0 else f"|eigenvalue| <= {1.0 - margin:g}"
    sizes = np.abs(np.asarray(dataset["eigenvalue"].values, dtype=float))
    index = np.unravel_index(int(np.nanargmin(np.where(excluded, sizes, np.nan))), sizes.shape)
    cell = {a.name: a.values[int(i)] for a, i in zip(spec.axes, index)}
    found["closest"] = {"parameters": cell, "abs_eigenvalue": float(sizes[index])}
    probes, words = _advice(spec, spec.point(index))
    found["advice"] = probes
    where = ", ".join(f"{k}={v:.4g}" for k, v in cell.items()) or "the one design"
    not_gait = f" ({status.size - with_gait:,} without a gait: {failures})" if failed else ""
    found["line"] = (f"nothing admissible: all {with_gait:,} cells with a gait of {status.size:,} are excluded by "
                     f"require_stable ({rule}){not_gait}; the closest, at {where}, has |eigenvalue| "
                     f"{float(sizes[index]):.4g} and meets it {words or 'at no other speed or height (both are axes)'}; "
                     "change the gait or drop require_stable")
    return found
