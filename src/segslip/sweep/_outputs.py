"""What a sweep stores: the output variables, their fill values, the coordinates and the
attributes, and the labelled dataset (no numba here: ``segslip verify`` reads a store
without loading the solver)."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Mapping

import numpy as np

from .._version import __version__
from ..model import Status

if TYPE_CHECKING:  # type hints only: reading a store needs no leg model
    from ._spec import SweepSpec

#: stored outputs: name -> (dtype, long name, units); floats are NaN where status != ok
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
    "n_solutions": ("int16", "fixed points the coarse scan resolved", ""),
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
#: the outputs a chunk writes (the performance index is written once, over the whole grid)
CHUNK_OUTPUTS = tuple(name for name in OUTPUTS if name != "performance_index")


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


def dataset_attributes(spec: SweepSpec) -> dict:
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
        "segslip_version": __version__,
        "status_table": json.dumps({str(k): v for k, v in Status.table().items()}),
        "model": "docs/model.md (passive fixed point, losses eqs. 13-17, mobility eq. 18, index eq. 19)",
    }


def coordinates(spec: SweepSpec) -> dict:
    """The axes as xarray coordinates (values, units, scale)."""
    return {a.name: (a.name, np.asarray(a.values, dtype=float), {"units": AXIS_UNITS.get(a.name, ""),
                                                                  "scale": a.scale}) for a in spec.axes}


def make_dataset(spec: SweepSpec, arrays: Mapping[str, np.ndarray]):
    """The labelled xarray Dataset of a sweep from its output arrays.

    Returns
    -------
    xarray.Dataset
    """
    import xarray as xr

    dims = spec.axis_names
    variables = {name: (dims, np.asarray(arrays[name]), {"long_name": OUTPUTS[name][1], "units": OUTPUTS[name][2]})
                 for name in OUTPUTS}
    return xr.Dataset(variables, coords=coordinates(spec), attrs=dataset_attributes(spec))
