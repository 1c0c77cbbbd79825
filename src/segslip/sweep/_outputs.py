"""What a sweep stores: the output variables, their fill values, the coordinates and the
attributes, and the labelled dataset (no numba here: ``segslip verify`` reads a store
without loading the solver)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence, Union

import numpy as np

from .._version import __version__
from ..model import Status
from ..model.units import DERIVED_COMPANIONS, SI_COMPANIONS, SI_UNITS
from ._constraints import wants

# (no import of ._spec here, not even for type hints: _spec imports this module; a
# ``spec`` argument is a segslip.sweep.SweepSpec)

#: the standard outputs, stored by every sweep: name -> (dtype, long name, units); floats
#: are NaN where status != ok (optional outputs: ``OPTIONAL_OUTPUTS``)
OUTPUTS: dict[str, tuple[str, str, str]] = {
    "status": ("int16", "status code (see the status_table attribute)", ""),
    "touchdown_angle_deg": ("float64", "touchdown angle of the gait", "deg"),
    "apex_height": ("float64", "apex height after the stride", "l0"),
    "apex_speed": ("float64", "apex speed after the stride", "sqrt(g l0)"),
    "eigenvalue": ("float64", "eigenvalue of the return map on the energy level", ""),
    "stable": ("bool", "self-stable (|eigenvalue| < 1)", ""),
    "residual": ("float64", "fixed-point residual |h' - h|", "l0"),
    "iterations": ("int32", "full-accuracy strides of the Newton solve", ""),
    "evaluations": ("int32", "strides evaluated for the point", ""),
    "fall_time": ("float64", "flight time apex to touchdown", "sqrt(l0/g)"),
    "stance_time": ("float64", "stance time", "sqrt(l0/g)"),
    "rise_time": ("float64", "flight time liftoff to apex", "sqrt(l0/g)"),
    "stride_time": ("float64", "stride time", "sqrt(l0/g)"),
    "stride_length": ("float64", "stride length", "l0"),
    "mean_speed": ("float64", "mean forward speed", "sqrt(g l0)"),
    "peak_force": ("float64", "peak leg force", "m g"),
    "min_leg_length": ("float64", "shortest leg length in stance", "l0"),
    "min_knee_angle_deg": ("float64", "smallest knee angle in stance", "deg"),
    "leg_loss": ("float64", "leg loss Em* (eq. 13)", "m g l0"),
    "ground_damping_loss": ("float64", "ground damping loss (eq. 15)", "m g l0"),
    "ground_stored": ("float64", "energy left in the ground at liftoff", "m g l0"),
    "ground_work": ("float64", "work done on the ground", "m g l0"),
    "ground_loss": ("float64", "ground loss Eg* (eqs. 14-15, storage option applied)", "m g l0"),
    "cost_of_locomotion": ("float64", "cost of locomotion e* (eq. 17)", ""),
    "stance_mobility_integral": ("float64", "integral of l1 l2 |sin phi| dt over stance", "l0^2 sqrt(l0/g)"),
    "thigh_length": ("float64", "thigh length l1", "l0"),
    "shank_length": ("float64", "shank length l2", "l0"),
    "mobility": ("float64", "mobility omega (eq. 18, options omega_at/omega_units)", ""),
    "performance_index": ("float64", "performance index PI (eq. 19, least is best)", ""),
}
INT_FILL = -1
#: the output written once over the whole grid, after every chunk (not by a chunk)
GRID_OUTPUT = "performance_index"
#: the standard outputs a chunk writes (the performance index is written once, over the whole grid)
CHUNK_OUTPUTS = tuple(name for name in OUTPUTS if name != GRID_OUTPUT)


@dataclass(frozen=True)
class OptionalOutput:
    """An output a sweep stores only when its spec asks for it.

    Parameters
    ----------
    dtype, long_name, units : str
        As for ``OUTPUTS``.
    enabled_by : str or callable
        The name of a boolean setting of ``segslip.model.options`` read from the spec's
        options (``[options] stable_window = true``), or a function ``spec -> bool`` (for
        a request that is not one setting, e.g. a section of the spec).
    """

    dtype: str
    long_name: str
    units: str
    enabled_by: Union[str, Callable[[Any], bool]]

    def enabled(self, spec) -> bool:
        """Whether ``spec`` asks for this output."""
        if callable(self.enabled_by):
            return bool(self.enabled_by(spec))
        return bool(spec.option_values.get(self.enabled_by, False))


def _actuated_wanted(spec) -> bool:
    """The actuated outputs are stored with ``actuated = true``, and when the index ranks
    by them (``cost = "actuated"``)."""
    values = spec.option_values
    return (bool(values.get("actuated", False)) or values.get("cost") == "actuated"
            or wants(values, "actuated_cost") or wants(values, "actuator_peak_power"))


def _loads_wanted(spec) -> bool:
    """The internal loads are stored with ``internal_loads = true``, and when a constraint
    limits the knee torque."""
    values = spec.option_values
    return bool(values.get("internal_loads", False)) or wants(values, "peak_knee_torque")


def _viability_wanted(spec) -> bool:
    """The viability outputs are stored with ``robustness = true``, and when a constraint
    limits the viability measure."""
    values = spec.option_values
    return bool(values.get("robustness", False)) or wants(values, "viability_measure")


#: Optional outputs, stored only when the spec asks for them (``outputs_for``).
#:
#: Adding one takes two steps:
#:
#: 1. one entry here: ``"name": OptionalOutput(dtype, long name, units, enabled_by)``, where
#:    ``enabled_by`` is a boolean setting declared in ``segslip.model.options`` (group
#:    ``outputs``: it is then a ``[options]`` key of a spec, a ``SweepSpec.create(...,
#:    options=...)`` keyword and a store attribute) or a function ``spec -> bool``;
#: 2. the code computing it: a function in ``_evaluate.OPTIONAL_COMPUTE`` under the same
#:    name, ``f(spec, points, rows, data) -> {name: array, ...}`` (points: each point's
#:    settings; rows: the compiled solver's parameter rows; data: the standard outputs
#:    of the points, ``status`` among them). One function may return several outputs of
#:    one computation (register it under each name; it runs once). Fill non-ok points
#:    with ``fill_value(dtype)``.
#:
#: Everything else follows: the store's arrays, chunk writes, ``verify_store`` (which
#: checks exactly the outputs a store records), resume (the spec's ``outputs`` are part
#: of its hash, so a store made with other outputs is refused) and the dataset.
OPTIONAL_OUTPUTS: dict[str, OptionalOutput] = {
    # every fixed point of each design counted (the first-gait search then scans past the
    # first gait to the end of its grid; docs/model.md "The first gait")
    "n_solutions": OptionalOutput("int16", "fixed points the coarse scan resolved", "", "count_solutions"),
    # the total width of the self-stable touchdown-angle windows at the gait's energy
    # (segslip.stability_windows' scan; docs/model.md "Stability in design")
    "stable_window_deg": OptionalOutput("float64", "self-stable touchdown-angle window", "deg", "stable_window"),
    # the internal loads (segslip.cost.LOAD_PEAKS, written out here: this module loads no numba)
    "peak_knee_torque": OptionalOutput("float64", "peak knee torque over the stance", "m g l0", _loads_wanted),
    "peak_thigh_axial": OptionalOutput("float64", "peak thigh axial force over the stance", "m g", _loads_wanted),
    "peak_shank_axial": OptionalOutput("float64", "peak shank axial force over the stance", "m g", _loads_wanted),
    # the actuated gait under the spec's actuator settings (segslip.cost.solve_actuated;
    # docs/model.md "Actuated gait"): its status code, then NaN where it is not ok
    "actuated_status": OptionalOutput("int16", "status code of the actuated gait (see the status_table attribute)",
                                      "", _actuated_wanted),
    "actuated_touchdown_angle_deg": OptionalOutput("float64", "touchdown angle of the actuated gait", "deg",
                                                   _actuated_wanted),
    "actuator_magnitude": OptionalOutput("float64", "the actuator's magnitude (hip torque [m g l0], gain, or "
                                         "stroke [l0])", "", _actuated_wanted),
    "actuated_positive_work": OptionalOutput("float64", "the actuator's positive work per stride", "m g l0",
                                             _actuated_wanted),
    "actuated_cost": OptionalOutput("float64", "actuated cost: positive actuator work / stride length", "",
                                    _actuated_wanted),
    "actuated_cost_regen": OptionalOutput("float64", "(positive - eta negative actuator work) / stride length", "",
                                          _actuated_wanted),
    "actuator_peak": OptionalOutput("float64", "peak actuator torque [m g l0] or force [m g]", "", _actuated_wanted),
    "actuator_peak_power": OptionalOutput("float64", "peak actuator power", "m g sqrt(g l0)", _actuated_wanted),
    "actuated_spectral_radius": OptionalOutput("float64", "largest |eigenvalue| of the actuated 2-D return map", "",
                                               _actuated_wanted),
    "actuated_stable": OptionalOutput("bool", "the actuated gait is stable (spectral radius < 1)", "", _actuated_wanted),
    # the robustness of each design's gait (segslip.robustness's numbers, docs/model.md
    # "Robustness in design"), its viability grid set by robustness_heights x robustness_angles;
    # the steps also when the index requires a minimum step down (min_step_down)
    "max_step_down": OptionalOutput("float64", "largest step down survived for 50 strides, open loop", "l0",
                                    lambda spec: _steps_asked(spec)),
    "max_step_up": OptionalOutput("float64", "largest step up survived for 50 strides, open loop", "l0",
                                  lambda spec: _steps_asked(spec)),
    "viability_measure": OptionalOutput("float64", "fraction of touchdown angles keeping the gait's apex viable",
                                        "", _viability_wanted),
    "viable_fraction": OptionalOutput("float64", "viability kernel's share of the height x angle grid at the "
                                      "gait's energy", "", _viability_wanted),
}
#: the actuated outputs, one computation
ACTUATED_OUTPUTS = tuple(name for name, extra in OPTIONAL_OUTPUTS.items() if extra.enabled_by is _actuated_wanted)


def _steps_asked(spec) -> bool:
    """Whether a sweep of ``spec`` stores the steps: with the robustness outputs, or when
    its index requires a minimum step down."""
    opts = spec.option_values
    return bool(opts.get("robustness")) or wants(opts, "max_step_down")


def _has_robot(spec) -> bool:
    """Whether the spec has a ``[robot]``: its outputs then get SI companions."""
    return getattr(spec, "robot", None) is not None


def output_table(name: str) -> tuple[str, str, str]:
    """(dtype, long name, units) of a standard or optional output.

    Raises
    ------
    ValueError
        An output this segslip does not know (a store made by another version).
    """
    if name in OUTPUTS:
        return OUTPUTS[name]
    if name in OPTIONAL_OUTPUTS:
        extra = OPTIONAL_OUTPUTS[name]
        return extra.dtype, extra.long_name, extra.units
    raise ValueError(f"unknown sweep output {name!r} (this segslip knows {', '.join([*OUTPUTS, *OPTIONAL_OUTPUTS])})")


#: the SI companions of the stored outputs, stored when the spec has a ``[robot]``
#: (docs/model.md "Units"; ``segslip.model.units.si_companions``, computed per chunk from
#: the points' own outputs): SI name -> (the output it converts, "" for a derived one; SI
#: unit). An optional output's companion is stored when that output is.
SI_OUTPUTS: dict[str, tuple[str, str]] = {
    **{si: (name, SI_UNITS[quantity]) for name, (si, quantity) in SI_COMPANIONS.items()
       if name in OUTPUTS or name in OPTIONAL_OUTPUTS},
    **{si: ("", SI_UNITS[quantity]) for si, quantity in DERIVED_COMPANIONS.items()},
}
_DERIVED_LONG_NAMES = {"energy_per_stride_j": "energy lost per stride, leg + ground (eq. 17's numerator)",
                       "mean_power_w": "mean power lost: energy per stride / stride time"}


def _companion_enabled(name: str) -> Callable[[Any], bool]:
    """When the SI companion of output ``name`` is stored: with a robot, and, for an
    optional output, when the spec stores that output."""
    source = OPTIONAL_OUTPUTS.get(name)
    if source is None:
        return _has_robot
    return lambda spec: _has_robot(spec) and source.enabled(spec)


OPTIONAL_OUTPUTS.update({
    si: OptionalOutput("float64", f"{output_table(name)[1]} (SI)" if name else _DERIVED_LONG_NAMES[si], unit,
                       _companion_enabled(name))
    for si, (name, unit) in SI_OUTPUTS.items()})


def outputs_for(spec) -> dict[str, tuple[str, str, str]]:
    """The outputs a sweep of ``spec`` stores: the standard ``OUTPUTS`` (in their order)
    and then the optional ones it asks for (in ``OPTIONAL_OUTPUTS`` order).

    Parameters
    ----------
    spec : SweepSpec

    Returns
    -------
    dict
        name -> (dtype, long name, units).

    Examples
    --------
    >>> from segslip.sweep import SweepSpec
    >>> "stable_window_deg" in outputs_for(SweepSpec.create(options={"stable_window": True}))
    True
    """
    chosen = dict(OUTPUTS)
    chosen.update({name: output_table(name) for name, extra in OPTIONAL_OUTPUTS.items() if extra.enabled(spec)})
    return chosen


def chunk_outputs(names: Sequence[str]) -> tuple[str, ...]:
    """The outputs among ``names`` that each chunk writes (all but the performance index)."""
    return tuple(name for name in names if name != GRID_OUTPUT)


def stored_outputs(spec_dict: Mapping[str, Any]) -> tuple[str, ...]:
    """The outputs of a store from its recorded canonical spec (``SweepSpec.to_dict``):
    its ``outputs`` list, or the standard outputs for a store made before specs recorded
    them.

    Raises
    ------
    ValueError
        A recorded output this segslip does not know.
    """
    names = tuple(spec_dict.get("outputs") or OUTPUTS)
    for name in names:
        output_table(name)
    return names


def fill_value(dtype: str):
    """The value of a not-computed cell: -1 for integers, False for booleans, NaN else."""
    return INT_FILL if "int" in dtype else (False if dtype == "bool" else np.nan)


def status_counts(status: np.ndarray) -> dict[str, int]:
    """Status name -> number of points (``not computed`` for the fill value)."""
    codes, numbers = np.unique(np.asarray(status), return_counts=True)
    out = {}
    for code, n in zip(codes, numbers):
        name = "not computed" if int(code) == INT_FILL else Status.from_code(int(code)).value
        out[name] = int(n)
    return out


# ------------------------------------------------------------------ the dataset
AXIS_UNITS = {"knee_angle": "deg", "speed": "sqrt(g l0)", "height": "l0"}


def dataset_attributes(spec) -> dict:
    """Store attributes: the full spec, every setting under its ``segslip.model.options``
    name, the package version and the status table (JSON strings, so any Zarr or netCDF
    reader keeps them).

    Returns
    -------
    dict
    """
    settings = spec.settings()
    return {
        "title": f"segslip sweep ({spec.kind} leg)",
        "spec": spec.canonical_json(),
        "spec_hash": spec.spec_hash(),
        "options": json.dumps({**settings, "pi_formula": "PI = w_omega*omega/max(omega) + w_e*e*/min(e*), least "
                               "is best"}, sort_keys=True),
        "axes": json.dumps(list(spec.axis_names)),
        "outputs": json.dumps(list(outputs_for(spec))),
        "segslip_version": __version__,
        "status_table": json.dumps({str(k): v for k, v in Status.table().items()}),
        "model": "docs/model.md (passive fixed point, losses eqs. 13-17, mobility eq. 18, index eq. 19)",
    }


def coordinates(spec) -> dict:
    """The axes as xarray coordinates (values, units, scale)."""
    return {a.name: (a.name, np.asarray(a.values, dtype=float), {"units": AXIS_UNITS.get(a.name, ""),
                                                                  "scale": a.scale}) for a in spec.axes}


def make_dataset(spec, arrays: Mapping[str, np.ndarray]):
    """The labelled xarray Dataset of a sweep from its output arrays.

    Returns
    -------
    xarray.Dataset
    """
    import xarray as xr

    dims = spec.axis_names
    variables = {name: (dims, np.asarray(arrays[name]), {"long_name": long_name, "units": units})
                 for name, (_, long_name, units) in outputs_for(spec).items()}
    return xr.Dataset(variables, coords=coordinates(spec), attrs=dataset_attributes(spec))
