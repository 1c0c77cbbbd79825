"""Evaluating grid points: legs packed for the compiled solver, the passive fixed points
and their stored outputs, and the labelled dataset with its attributes.

Every point is computed only from its own inputs (``segslip.gaits.fixed_point_batch`` is
row-independent, bit for bit), so a block's outputs do not depend on how the grid was
chunked. docs/model.md "Return map and fixed points" (the solve), "Losses and cost of
locomotion" (eqs. 13-17), "Mobility and performance index" (eqs. 18-19).
"""

from __future__ import annotations

import itertools
import math
import os
import time
from types import SimpleNamespace
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from .._core import legforce as core
from .._core import stance as st
from ..cost import LOAD_PEAKS, cost_of_locomotion, ground_loss, mobility_array, peak_loads_array, performance_index_array
from ..cost import ACTUATORS, solve_actuated
from ..gaits import fixed_point_batch, stable_window_widths
from ..model import LEGS, Status, build_ground, build_leg, leg_class, options
from ..stride_map import DEFAULT_TOLERANCES, OK_FIELDS, REACHED_FIELDS, core_parameters
from ._outputs import ACTUATED_OUTPUTS, OPTIONAL_OUTPUTS, OUTPUTS, SI_OUTPUTS, dataset_attributes, fill_value
from ._robust import ROBUSTNESS_OUTPUTS, robustness_outputs
from ._si import si_outputs
from ._constraints import limits, meets_all, require_outputs
from ._spec import BOUNDARY_STEPS, OUTPUT_SETTINGS, SCAN_POINTS, WINDOW_SCAN, SweepSpec

# the stored outputs read from one core slot each (``segslip._core.layouts.STRIDE_OUTPUTS``),
# in slot order: those of the stride's fields a sweep stores (``OUTPUTS``), but the gait's
# apex (stored first, beside the touchdown angle) and the knee angle (converted to degrees)
_SLOTS = tuple(sorted(((name, slot) for name, slot in OK_FIELDS + REACHED_FIELDS
                       if name in OUTPUTS and name not in ("apex_height", "apex_speed", "min_knee_angle_deg")),
                      key=lambda pair: pair[1]))


def mobility_from(data: Mapping[str, np.ndarray], rest_knee_angle, omega_at: str, omega_units: str) -> np.ndarray:
    """Mobility (eq. 18) from stored outputs: ``segslip.cost.mobility_array`` on the
    columns a store holds, under the sweep's name for it.

    Parameters
    ----------
    data : mapping
        ``status``, ``thigh_length``, ``shank_length`` and what ``omega_at`` needs.
    rest_knee_angle : array_like
        phi0 [rad].
    omega_at, omega_units : str
        docs/model.md "Mobility and performance index" options.

    Returns
    -------
    numpy.ndarray
    """
    return mobility_array(data, rest_knee_angle, omega_at, omega_units)


# ---------------------------------------------------------------- computing points
def point_rows(spec: SweepSpec, values_list: Sequence[Mapping[str, Any]]):
    """The compiled solver's inputs for a list of points.

    Parameters
    ----------
    spec : SweepSpec
    values_list : sequence of mapping
        Each point's settings (``SweepSpec.point``).

    Returns
    -------
    tuple
        (parameter rows, speeds, heights, storages): legs and grounds built by
        ``segslip.model.build_leg``/``build_ground``, packed as ``fixed_point`` packs them.
    """
    rows = np.empty((len(values_list), core.N_PARAMS))
    speeds = np.empty(len(values_list))
    heights = np.empty(len(values_list))
    storages = []
    cache: dict = {}
    grounds: dict = {}  # a plane of leg designs has one ground: built (and packed into rows) once
    ground_names = tuple(options.defaults("ground"))
    for i, values in enumerate(values_list):
        given = {"leg": spec.kind, **{k: v for k, v in values.items() if v is not None}}
        key = tuple(sorted((k, v) for k, v in given.items() if k not in ("speed", "height")))
        row = cache.get(key)
        if row is None:
            leg = build_leg(given)  # checks every given value, the ground's among them
            ground_key = tuple(given.get(name) for name in ground_names)
            ground = grounds.get(ground_key)
            if ground is None:
                ground = grounds[ground_key] = build_ground(given)
            row = core_parameters(leg, ground, DEFAULT_TOLERANCES, sensitivity=True)
            cache[key] = row
        rows[i] = row
        speeds[i] = values["speed"]
        heights[i] = values["height"]
        storages.append(values["ground_storage"])
    return rows, speeds, heights, storages


def solve_points(rows: np.ndarray, speeds: np.ndarray, heights: np.ndarray, storage_lost: np.ndarray,
                 omega_at: str, omega_units: str, gaits: dict | None = None,
                 count_solutions: bool = False) -> dict[str, np.ndarray]:
    """Fixed points of many rows (serial compiled kernel, each row on its own) and their
    outputs (``CHUNK_OUTPUTS``).

    ``gaits``, when given, keeps each row's fixed point by its exact inputs (packed leg,
    speed, height, the ground's storage rule): a row met before is not solved again. The
    fixed point does not depend on the index options (``omega_at``, ``omega_units``), which
    only enter the outputs computed from it here; the storage rule enters its status (a
    gait whose losses exceed its energy is ``losses_exceed_energy``, ``fixed_point_batch``).
    A row that is not ok, that one included, has NaN outputs: it takes no part in the
    index or the optimum. ``count_solutions`` adds ``n_solutions`` (the optional output of
    that name: each row's search then scans past its first gait).

    Returns
    -------
    dict of str to numpy.ndarray
    """
    storage_lost = np.broadcast_to(np.asarray(storage_lost, dtype=bool), speeds.shape)
    if gaits is None:
        result = fixed_point_batch(rows, speeds, heights, parallel=False, scan_points=SCAN_POINTS,
                                   boundary_steps=BOUNDARY_STEPS, storage_lost=storage_lost,
                                   count_solutions=count_solutions)
        return outputs_from_batch(rows, result, storage_lost, omega_at, omega_units)
    # the storage rule is in the key: it decides whether the gait's losses exceed its energy
    keys = [(row.tobytes(), float(speed), float(height), bool(lost), bool(count_solutions))
            for row, speed, height, lost in zip(rows, speeds, heights, storage_lost)]
    new = [i for i, key in enumerate(keys) if key not in gaits]
    if new:
        solved = fixed_point_batch(rows[new], speeds[new], heights[new], parallel=False, scan_points=SCAN_POINTS,
                                   boundary_steps=BOUNDARY_STEPS, storage_lost=storage_lost[new],
                                   count_solutions=count_solutions)
        for j, i in enumerate(new):  # one-row slices, joined below by one concatenate per output
            gaits[keys[i]] = {name: values[j:j + 1] for name, values in solved.items()}
    result = {name: np.concatenate([gaits[key][name] for key in keys]) for name in gaits[keys[0]]}
    return outputs_from_batch(rows, result, storage_lost, omega_at, omega_units)


def outputs_from_batch(rows, result, storage_lost, omega_at: str, omega_units: str) -> dict[str, np.ndarray]:
    """Stored outputs from ``fixed_point_batch`` results (docs/model.md eqs. 13-18).

    Returns
    -------
    dict of str to numpy.ndarray
        Floats NaN where the status is not ok.
    """
    status = result["status"].astype(np.int16)
    ok = status == st.OK
    # every stride slot, NaN where there is no gait, one contiguous row per slot (one
    # numpy call for all of them: a single point's outputs are mostly call overhead)
    columns = np.where(ok, result["stride_out"].T, np.nan)

    def slot(index):
        return columns[index]

    data: dict[str, np.ndarray] = {"status": status}
    data["touchdown_angle_deg"] = np.where(ok, np.degrees(result["touchdown_angle"]), np.nan)
    data["apex_height"] = slot(st.O_APEX_HEIGHT)
    data["apex_speed"] = slot(st.O_APEX_SPEED)
    data["eigenvalue"] = np.where(ok, result["eigenvalue"], np.nan)
    data["stable"] = ok & (np.abs(np.nan_to_num(result["eigenvalue"], nan=2.0)) < 1.0)
    data["residual"] = np.where(ok, result["residual"], np.nan)
    data["iterations"] = result["iterations"].astype(np.int32)
    data["evaluations"] = result["evaluations"].astype(np.int32)
    if "n_solutions" in result:  # counted (count_solutions)
        data["n_solutions"] = result["n_solutions"].astype(np.int16)
    for name, index in _SLOTS:
        data[name] = slot(index)
    data["min_knee_angle_deg"] = np.degrees(slot(st.O_MIN_KNEE_ANGLE))
    data["ground_loss"] = ground_loss(data["ground_damping_loss"], data["ground_stored"], storage_lost)  # eq. 15
    data["cost_of_locomotion"] = cost_of_locomotion(data["leg_loss"], data["ground_loss"], data["stride_length"])
    knee = np.isin(rows[:, core.P_KIND], [cls.code for cls in LEGS.values() if cls.segmented])
    data["thigh_length"] = np.where(knee, rows[:, core.P_THIGH], np.nan)
    data["shank_length"] = np.where(knee, rows[:, core.P_SHANK], np.nan)
    if not np.any(knee):  # straight legs carry no knee angle
        data["min_knee_angle_deg"] = np.full(status.shape, np.nan)
    data["mobility"] = mobility_array(data, rows[:, core.P_REST_KNEE], omega_at, omega_units)
    return data


def compute_block(spec: SweepSpec, slices: Sequence[slice]) -> dict[str, np.ndarray]:
    """Outputs of the points of one block of the grid, shaped like the block: the unit of
    work sent to a process or a Dask worker.

    Parameters
    ----------
    spec : SweepSpec
    slices : sequence of slice
        The block, one slice per axis.

    Returns
    -------
    dict of str to numpy.ndarray
    """
    delay = float(os.environ.get("SEGSLIP_TEST_CHUNK_DELAY", "0") or 0)  # test-only: widen the kill window
    ranges = [range(s.start, s.stop) for s in slices]
    block_shape = tuple(len(r) for r in ranges)
    points = [spec.point(index) for index in itertools.product(*ranges)]
    rows, speeds, heights, storages = point_rows(spec, points)
    opts = spec.option_values
    data = solve_points(rows, speeds, heights, np.array([s == "lost" for s in storages]), opts["omega_at"],
                        opts["omega_units"], count_solutions=bool(opts["count_solutions"]))
    data.update(optional_outputs(spec, points, rows, data))
    if delay > 0:
        time.sleep(delay)
    return {name: values.reshape(block_shape) for name, values in data.items()}


def admissible(spec: SweepSpec, arrays: Mapping[str, Any]) -> np.ndarray:
    """Which designs the spec lets the index, the best cell and the optimiser consider
    (docs/model.md "Stability in design", "Constraints in design"): every design (a failed
    one is left out by its NaN objective); with ``require_stable`` only the self-stable
    ones, |eigenvalue| <= 1 - stability_margin (|eigenvalue| < 1 at margin 0); with
    constraints (``segslip.sweep.CONSTRAINTS``: ``max_knee_torque``, ``min_step_down``,
    ...) only those within every limit. Under a requirement a design without the number
    it needs is not admissible, and at margin 0 one on the edge (|eigenvalue| = 1) is not
    either.

    Parameters
    ----------
    spec : SweepSpec
    arrays : mapping
        The designs' outputs (a dataset, or output name -> array): ``eigenvalue`` with
        ``require_stable``, and what each constraint's quantity is computed from.

    Returns
    -------
    numpy.ndarray of bool

    Raises
    ------
    ValueError
        An output a requirement needs is missing: the message names the sweep option
        that stores it.
    """
    opts = spec.option_values
    names = set(arrays.keys())
    if opts["require_stable"] and "eigenvalue" not in names:
        raise ValueError("require_stable needs the eigenvalue of every design")
    require_outputs(spec, names)
    shape = np.shape(np.asarray(getattr(arrays["status"], "values", arrays["status"])))
    keep = np.ones(shape, dtype=bool)
    if opts["require_stable"]:
        keep &= stable_enough(spec, getattr(arrays["eigenvalue"], "values", arrays["eigenvalue"]))
    return keep & meets_all(spec, arrays, shape)


def stable_enough(spec: SweepSpec, eigenvalue) -> np.ndarray:
    """The stability rule of ``require_stable`` alone: |eigenvalue| <= 1 - stability_margin
    (|eigenvalue| < 1 at margin 0); NaN never passes."""
    size = np.abs(np.asarray(eigenvalue, dtype=float))
    margin = float(spec.option_values["stability_margin"])
    with np.errstate(invalid="ignore"):
        return size < 1.0 if margin == 0.0 else size <= 1.0 - margin


def ranked_cost(spec: SweepSpec, arrays: Mapping[str, Any]):
    """The cost the index ranks (setting ``cost``): ``cost_of_locomotion`` (e*), or
    ``actuated_cost`` of the actuated outputs."""
    return arrays["actuated_cost" if spec.option_values.get("cost") == "actuated" else "cost_of_locomotion"]


def constrained(spec: SweepSpec) -> bool:
    """Whether the spec's index excludes designs (``require_stable`` or a constraint)."""
    return bool(spec.option_values["require_stable"]) or bool(limits(spec))


def index_of(spec: SweepSpec, cost, omega, arrays: Mapping[str, Any] | None = None) -> np.ndarray:
    """The performance index (eq. 19) over the whole grid under the spec's options.

    With ``require_stable`` or a constraint a design that is not admissible
    (``admissible``) is treated like a failed one: its index is NaN, and it takes no part
    in the normalisers min(e*) and max(omega) either, so the index ranks the admissible
    designs among themselves.

    Parameters
    ----------
    spec : SweepSpec
    cost, omega : array_like
        e* and omega per design.
    arrays : mapping, optional
        The designs' outputs ``admissible`` reads; needed with a requirement.

    Returns
    -------
    numpy.ndarray
    """
    opts = spec.option_values
    cost = np.asarray(cost, dtype=float)
    omega = np.asarray(omega, dtype=float)
    if constrained(spec):
        keep = admissible(spec, arrays)
        cost, omega = np.where(keep, cost, np.nan), np.where(keep, omega, np.nan)
    return performance_index_array(cost, omega, opts["w_e"], opts["w_omega"], opts["form"])


# ---------------------------------------------------------------- optional outputs
def _stable_window(spec: SweepSpec, points: Sequence[Mapping[str, Any]], rows: np.ndarray,
                   data: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """``stable_window_deg``: the total width of the self-stable touchdown-angle windows
    at each ok design's gait energy E = speed^2/2 + height (the apex the sweep gives),
    scanned over ``WINDOW_SCAN`` (``segslip.gaits.stable_window_widths``, the scan of
    ``segslip.stability_windows``); NaN where the design has no gait."""
    ok = np.asarray(data["status"]) == st.OK
    energies = np.array([0.5 * p["speed"] ** 2 + p["height"] for p in points])
    out = np.full(len(points), fill_value(OPTIONAL_OUTPUTS["stable_window_deg"].dtype))
    if np.any(ok):
        out[ok] = stable_window_widths(rows[ok], energies[ok], angles=WINDOW_SCAN["angles"],
                                       step=WINDOW_SCAN["step"], scan_points=WINDOW_SCAN["scan_points"])
    return {"stable_window_deg": out}


def _internal_loads(spec: SweepSpec, points: Sequence[Mapping[str, Any]], rows: np.ndarray,
                    data: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The peak internal loads over each ok design's stance (``segslip.cost.peak_loads_array``:
    peaks of |load(l)| over [min leg length, 1]); NaN where the design has no gait."""
    shortest = np.where(np.asarray(data["status"]) == st.OK, data["min_leg_length"], np.nan)
    return peak_loads_array(rows, shortest, tuple(LOAD_PEAKS))


#: actuated output -> the ``solve_actuated`` number it stores
_ACTUATED_NUMBERS = {"actuated_touchdown_angle_deg": "touchdown_angle_deg", "actuator_magnitude": "magnitude",
                     "actuated_positive_work": "positive_work", "actuated_cost": "actuated_cost",
                     "actuated_cost_regen": "actuated_cost_regen", "actuator_peak": "peak_actuator",
                     "actuator_peak_power": "peak_actuator_power", "actuated_spectral_radius": "spectral_radius",
                     "actuated_stable": "stable"}


def _actuated(spec: SweepSpec, points: Sequence[Mapping[str, Any]], rows: np.ndarray,
              data: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The actuated gait of every design with a passive gait (``segslip.cost.solve_actuated``,
    started from the passive gait's touchdown angle and losses, as ``actuated_gait``
    starts), under the spec's actuator settings; ``actuated_status`` says why where it is
    not ok, and the numbers are the fill value there."""
    opts = spec.option_values
    chosen = ACTUATORS[opts["actuator"]]
    out = {name: np.full(len(points), fill_value(OPTIONAL_OUTPUTS[name].dtype), dtype=OPTIONAL_OUTPUTS[name].dtype)
           for name in ACTUATED_OUTPUTS}
    status = np.asarray(data["status"])
    for i, point in enumerate(points):
        if status[i] != st.OK:
            out["actuated_status"][i] = Status.NO_FIXED_POINT.code  # no passive gait to start from
            continue
        angle = math.radians(float(data["touchdown_angle_deg"][i]))
        loss = float(data["leg_loss"][i] + data["ground_damping_loss"][i] + data["ground_stored"][i])
        passive = SimpleNamespace(min_leg_length=float(data["min_leg_length"][i]),
                                  peak_force=float(data["peak_force"][i]))
        u0 = chosen.first_guess(loss, angle, passive, rows[i])
        found, _, numbers = solve_actuated(rows[i], chosen, float(point["height"]), float(point["speed"]), angle, u0,
                                           opts["regeneration_efficiency"], opts["thrust_time"])
        out["actuated_status"][i] = found.code
        if found.code == st.OK:
            for name, key in _ACTUATED_NUMBERS.items():
                value = numbers[key]
                out[name][i] = fill_value(OPTIONAL_OUTPUTS[name].dtype) if value is None else value
    return out


def _robustness(spec: SweepSpec, points: Sequence[Mapping[str, Any]], rows: np.ndarray,
                data: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The robustness outputs the spec stores (``_robust.robustness_outputs``): all four
    with ``robustness``, the steps alone when only ``min_step_down`` asks for them, the
    viability alone under ``min_viability_measure``."""
    found = robustness_outputs(spec, points, rows, data, viability="viability_measure" in spec.outputs)
    return {name: values for name, values in found.items() if name in spec.outputs}


def _n_solutions(spec: SweepSpec, points: Sequence[Mapping[str, Any]], rows: np.ndarray,
                 data: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """``n_solutions``: counted by the fixed-point solve itself (``compute_block`` asks
    ``solve_points`` for it under ``count_solutions``), so it is among ``data`` already."""
    return {"n_solutions": data["n_solutions"]}


#: optional output name -> the function computing it (see ``OPTIONAL_OUTPUTS``)
OPTIONAL_COMPUTE: dict[str, Callable[..., dict[str, np.ndarray]]] = {
    "n_solutions": _n_solutions,
    "stable_window_deg": _stable_window,
    **{name: _internal_loads for name in LOAD_PEAKS},  # one call gives all three
    **{name: _actuated for name in ACTUATED_OUTPUTS},  # one solve gives them all
    **{name: _robustness for name in ROBUSTNESS_OUTPUTS},  # one call gives all four
    **{name: si_outputs for name in SI_OUTPUTS},  # the SI companions: one call gives them all
}


def optional_outputs(spec: SweepSpec, points: Sequence[Mapping[str, Any]], rows: np.ndarray,
                     data: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The optional outputs the spec asks for (``SweepSpec.outputs``) at these points.

    Parameters
    ----------
    spec : SweepSpec
    points : sequence of mapping
        Each point's settings.
    rows : numpy.ndarray
        Their compiled-solver rows (``point_rows``).
    data : mapping
        Their standard outputs.

    Returns
    -------
    dict of str to numpy.ndarray
        One flat array per optional output (a function that computes several runs once),
        in ``OPTIONAL_OUTPUTS`` order, each function seeing the ones before it.
    """
    found: dict[str, np.ndarray] = {}
    for name in spec.outputs:
        if name in OPTIONAL_OUTPUTS and name not in found:
            # the outputs found so far are inputs too: the SI companions of the loads
            found.update(OPTIONAL_COMPUTE[name](spec, points, rows, {**data, **found}))
    return found


def rest_knee_angles(spec: SweepSpec, dataset=None) -> np.ndarray:
    """phi0 [rad] at every grid point (from the knee_angle axis or its fixed value); NaN
    for straight legs."""
    shape = spec.shape
    if not leg_class(spec.kind).segmented:
        return np.full(shape, np.nan)
    if "knee_angle" in spec.axis_names:
        k = spec.axis_names.index("knee_angle")
        values = np.radians(np.asarray(spec.axes[k].values, dtype=float))
        view = [1] * len(shape)
        view[k] = len(values)
        return np.broadcast_to(values.reshape(view), shape)
    return np.full(shape, math.radians(float(spec.fixed_values["knee_angle"])))


def with_options(spec: SweepSpec, dataset, **options) -> tuple[SweepSpec, Any]:
    """The spec and dataset under other index options (omega_at, omega_units, w_e,
    w_omega, form, require_stable, stability_margin): mobility and the index are recomputed from the stored outputs, no
    fixed point is solved again (the dynamics options need a new sweep).

    Returns
    -------
    tuple of (SweepSpec, xarray.Dataset)
    """
    if new_outputs := sorted(set(options) & set(OUTPUT_SETTINGS)):
        raise ValueError(f"{', '.join(new_outputs)} changes what a sweep stores, not the index: run a new sweep")
    new_spec = spec.replace(options=options)
    opts = new_spec.option_values
    data = {name: dataset[name].values for name in ("status", "thigh_length", "shank_length", "min_leg_length",
                                                    "stance_mobility_integral", "stance_time")}
    mobility = mobility_array(data, rest_knee_angles(spec), opts["omega_at"], opts["omega_units"])
    require_outputs(new_spec, set(dataset.data_vars), "this sweep")
    index = index_of(new_spec, np.asarray(ranked_cost(new_spec, dataset)), mobility, dataset)
    new = dataset.copy()
    new["mobility"] = (dataset["mobility"].dims, mobility, dataset["mobility"].attrs)
    new["performance_index"] = (dataset["performance_index"].dims, index, dataset["performance_index"].attrs)
    new.attrs = dataset_attributes(new_spec)
    return new_spec, new
