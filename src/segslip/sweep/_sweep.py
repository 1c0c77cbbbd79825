"""Design sweeps: a spec (TOML or Python), its validation, chunked execution on local
processes or a Dask cluster, and the bounded continuous optimiser.

A sweep evaluates the passive fixed point (docs/model.md "Return map and fixed points": the
touchdown angle solved at the given apex speed and height) with its losses and cost of
locomotion (eqs. 13-17), eigenvalue and mobility (eq. 18) at every point of a grid over
any leg, gait or ground parameter, then the performance index (eq. 19) over the whole
grid. Every point is computed only from its own inputs
(``segslip.gaits.fixed_point_batch`` is row-independent, bit for bit), and the index is
computed after all chunks from the stored e* and omega, so a result is identical
whatever the backend, the number of workers and the chunk size.

The spec (TOML form, every key optional except those the leg kind needs)::

    [leg]
    kind = "linear-knee"          # straight | linear-knee | rotational-knee
    stiffness = 20.0
    attachment = [0.3, 0.6]       # or p1 = 0.3, p2 = 0.6
    damping_ratio = 0.1
    normalization = "touchdown"   # touchdown | knee
    damping = "reflected"         # reflected | knee
    [gait]
    speed = 1.6
    height = 1.05
    [ground]
    stiffness_ratio = 100.0       # also accepted as ground_stiffness_ratio
    damping_ratio = 0.5
    storage = "lost"
    [options]
    omega_at = "stance_min"       # stance_min | touchdown | stance_mean
    omega_units = "reach"         # reach | leg_length
    w_e = 1.0
    w_omega = -1.0
    form = "signed"               # signed | literal
    [axes]                        # any numeric parameter by its flat name
    segment_ratio = { start = 0.4, stop = 2.5, num = 40, scale = "log" }
    knee_angle = { start = 60, stop = 170, num = 45 }
    # or a list: damping_ratio = [0.05, 0.1, 0.2]

Flat parameter names: leg ``stiffness, segment_ratio, knee_angle, p1, p2,
damping_ratio, normalization, damping``; gait ``speed, height``; ground
``ground_stiffness_ratio, ground_damping_ratio, ground_storage``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import os
import sys
import time
from dataclasses import dataclass
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from ..model import validate as check
from .._core import legforce as core
from .._core import stance as st
from ..cost import mobility_array as mobility_from  # eq. 18, one implementation
from ..cost import performance_index_array  # eq. 19, one implementation

LEG_PARAMETERS = {
    "straight": ("stiffness", "damping_ratio", "damping"),
    "linear-knee": ("stiffness", "segment_ratio", "knee_angle", "p1", "p2", "damping_ratio", "normalization",
                    "damping"),
    "rotational-knee": ("stiffness", "segment_ratio", "knee_angle", "damping_ratio", "normalization", "damping"),
}
GAIT_PARAMETERS = ("speed", "height")
GROUND_PARAMETERS = ("ground_stiffness_ratio", "ground_damping_ratio", "ground_storage")
STRING_PARAMETERS = ("normalization", "damping", "ground_storage")
#: the documented defaults (the CLI's): r = 20, zeta = 0.1, apex speed 1.6, height 1.05, Ground()
DEFAULTS: dict[str, Any] = {
    "stiffness": 20.0, "segment_ratio": 1.0, "knee_angle": 110.0, "p1": 0.5, "p2": 0.5, "damping_ratio": 0.1,
    "normalization": "touchdown", "damping": "reflected", "speed": 1.6, "height": 1.05,
    "ground_stiffness_ratio": 100.0, "ground_damping_ratio": 0.5, "ground_storage": "lost",
}
OPTION_DEFAULTS: dict[str, Any] = {"omega_at": "stance_min", "omega_units": "reach", "w_e": 1.0, "w_omega": None,
                                   "form": "signed"}
SCALES = ("linear", "log")
#: solver settings of every sweep (recorded in the store; part of the spec hash)
SCAN_POINTS = 16
BOUNDARY_STEPS = 10
DEFAULT_CHUNK_SIZE = 1024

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


# --------------------------------------------------------------------------- spec
@dataclass(frozen=True)
class Axis:
    """One sweep axis: a parameter's flat name and its grid values (ascending or as
    listed; distinct). ``scale`` is how they were spaced (``linear``, ``log`` or
    ``list``)."""

    name: str
    values: tuple[float, ...]
    scale: str = "list"

    def to_dict(self) -> dict:
        return {"values": list(self.values), "scale": self.scale}


def make_axis(name: str, definition: Any) -> Axis:
    """An axis from a range table ``{start, stop, num, scale}`` or a list of values."""
    if isinstance(definition, Axis):
        return definition
    if isinstance(definition, Mapping):
        unknown = set(definition) - {"start", "stop", "num", "scale"}
        if unknown:
            raise ValueError(f"axis {name}: unknown key(s) {sorted(unknown)} (valid: start, stop, num, scale)")
        missing = {"start", "stop", "num"} - set(definition)
        if missing:
            raise ValueError(f"axis {name}: missing {sorted(missing)} (a range needs start, stop, num)")
        start = check.real(f"axis {name} start", definition["start"])
        stop = check.real(f"axis {name} stop", definition["stop"])
        num = definition["num"]
        if isinstance(num, bool) or not isinstance(num, (int, np.integer)) or num < 1:
            raise ValueError(f"axis {name}: num must be an integer >= 1, got {num!r}")
        scale = definition.get("scale", "linear")
        check.choice(f"axis {name} scale", scale, SCALES)
        if num > 1 and start == stop:
            raise ValueError(f"axis {name}: empty range (start = stop = {start:g} with num = {num})")
        if scale == "log":
            if start <= 0.0 or stop <= 0.0:
                raise ValueError(f"axis {name}: a log scale needs start and stop > 0, got {start:g}, {stop:g}")
            values = np.geomspace(start, stop, int(num))
        else:
            values = np.linspace(start, stop, int(num))
        return Axis(name, tuple(float(v) for v in values), scale)
    if isinstance(definition, (str, bytes)) or not isinstance(definition, Iterable):
        raise ValueError(f"axis {name}: give a list of values or a table {{start, stop, num, scale}}, "
                         f"got {definition!r}")
    values = list(definition)
    if not values:
        raise ValueError(f"axis {name}: empty list of values")
    numbers = tuple(check.real(f"axis {name} value", v) for v in values)
    if len(set(numbers)) != len(numbers):
        raise ValueError(f"axis {name}: repeated values in {list(numbers)}")
    return Axis(name, numbers, "list")


def _plain(value):
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return value


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: the leg kind, every fixed parameter (flat names, defaults
    filled in), the axes (in order; the grid is their product, last axis fastest) and
    the index options. Build one with ``SweepSpec.create(kind, fixed=..., axes=...,
    options=...)``, ``SweepSpec.from_dict`` (the TOML layout) or ``load_spec(path)``.
    Invalid input raises ValueError before any work starts."""

    kind: str
    fixed: tuple[tuple[str, Any], ...]
    axes: tuple[Axis, ...]
    options: tuple[tuple[str, Any], ...]

    # ---- construction ----
    @classmethod
    def create(cls, kind: str = "linear-knee", *, fixed: Mapping[str, Any] | None = None,
               axes: Mapping[str, Any] | Sequence[Axis] | None = None,
               options: Mapping[str, Any] | None = None) -> "SweepSpec":
        check.choice("leg kind", kind, tuple(LEG_PARAMETERS))
        allowed = LEG_PARAMETERS[kind] + GAIT_PARAMETERS + GROUND_PARAMETERS
        fixed = dict(fixed or {})
        unknown = sorted(set(fixed) - set(allowed))
        if unknown:
            raise ValueError(f"unknown parameter(s) {unknown} for a {kind} leg (valid: {', '.join(allowed)})")
        if isinstance(axes, Mapping):
            axis_list = [make_axis(name, d) for name, d in axes.items()]
        else:
            axis_list = [make_axis(a.name, a) for a in (axes or ())]
        names = [a.name for a in axis_list]
        if len(set(names)) != len(names):
            raise ValueError(f"an axis is given twice: {names}")
        for name in names:
            if name not in allowed:
                raise ValueError(f"unknown axis {name!r} for a {kind} leg (valid: "
                                 f"{', '.join(n for n in allowed if n not in STRING_PARAMETERS)})")
            if name in STRING_PARAMETERS:
                raise ValueError(f"axis {name}: only numeric parameters can be axes (sweep {name} by "
                                 "running one spec per choice)")
            if name in fixed:
                raise ValueError(f"{name} is both a fixed value and an axis; give it once")
        resolved = {name: fixed.get(name, DEFAULTS[name]) for name in allowed if name not in names}
        options = dict(options or {})
        unknown = sorted(set(options) - set(OPTION_DEFAULTS))
        if unknown:
            raise ValueError(f"unknown option(s) {unknown} (valid: {', '.join(OPTION_DEFAULTS)})")
        opts = {**OPTION_DEFAULTS, **options}
        check.choice("omega_at", opts["omega_at"], ("stance_min", "touchdown", "stance_mean"))
        check.choice("omega_units", opts["omega_units"], ("reach", "leg_length"))
        check.choice("form", opts["form"], ("signed", "literal"))
        if opts["w_omega"] is None:
            opts["w_omega"] = -1.0 if opts["form"] == "signed" else 1.0
        from ..cost import performance_index

        performance_index([1.0], [1.0], opts["w_e"], opts["w_omega"], opts["form"])  # its ValueError speaks
        opts["w_e"] = float(opts["w_e"])
        opts["w_omega"] = float(opts["w_omega"])
        spec = cls(kind, tuple(sorted((k, _plain(v)) for k, v in resolved.items())), tuple(axis_list),
                   tuple(sorted(opts.items())))
        spec.validate()
        return spec

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "SweepSpec":
        """From the TOML layout (sections leg, gait, ground, options, axes)."""
        if not isinstance(data, Mapping):
            raise ValueError(f"a sweep spec must be a table, got {data!r}")
        unknown = sorted(set(data) - {"leg", "gait", "ground", "options", "axes"})
        if unknown:
            raise ValueError(f"unknown section(s) {unknown} (valid: leg, gait, ground, options, axes)")
        for section in ("leg", "gait", "ground", "options", "axes"):
            if section in data and not isinstance(data[section], Mapping):
                raise ValueError(f"[{section}] must be a table, got {data[section]!r}")
        leg = dict(data.get("leg", {}))
        kind = leg.pop("kind", "linear-knee")
        check.choice("leg kind", kind, tuple(LEG_PARAMETERS))
        if "attachment" in leg:
            attachment = leg.pop("attachment")
            if isinstance(attachment, (str, bytes)) or not isinstance(attachment, Sequence) or len(attachment) != 2:
                raise ValueError(f"attachment must be a pair [p1, p2], got {attachment!r}")
            if "p1" in leg or "p2" in leg:
                raise ValueError("give either attachment = [p1, p2] or p1/p2, not both")
            leg["p1"], leg["p2"] = attachment
        fixed: dict[str, Any] = {}
        for key, value in leg.items():
            if key in GAIT_PARAMETERS or key in GROUND_PARAMETERS or key not in LEG_PARAMETERS[kind]:
                raise ValueError(f"[leg] unknown key {key!r} for a {kind} leg (valid: kind, attachment, "
                                 f"{', '.join(LEG_PARAMETERS[kind])})")
            fixed[key] = value
        for key, value in data.get("gait", {}).items():
            if key not in GAIT_PARAMETERS:
                raise ValueError(f"[gait] unknown key {key!r} (valid: {', '.join(GAIT_PARAMETERS)})")
            fixed[key] = value
        for key, value in data.get("ground", {}).items():
            name = key if key.startswith("ground_") else f"ground_{key}"
            if name not in GROUND_PARAMETERS:
                raise ValueError(f"[ground] unknown key {key!r} (valid: stiffness_ratio, damping_ratio, storage)")
            fixed[name] = value
        return cls.create(kind, fixed=fixed, axes=dict(data.get("axes", {})), options=dict(data.get("options", {})))

    # ---- views ----
    @property
    def fixed_values(self) -> dict[str, Any]:
        return dict(self.fixed)

    @property
    def option_values(self) -> dict[str, Any]:
        return dict(self.options)

    @property
    def axis_names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.axes)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a.values) for a in self.axes)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64)) if self.axes else 1

    def to_dict(self) -> dict:
        """The canonical form: every value resolved (recorded in stores and summaries)."""
        return {"kind": self.kind, "fixed": dict(self.fixed), "axes": {a.name: a.to_dict() for a in self.axes},
                "options": dict(self.options),
                "solver": {"scan_points": SCAN_POINTS, "boundary_steps": BOUNDARY_STEPS,
                           "tolerances": _tolerances().to_dict()}}

    def canonical_json(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))

    def spec_hash(self) -> str:
        """SHA-256 of the canonical spec: a store is resumed only by the same spec."""
        return hashlib.sha256(self.canonical_json().encode()).hexdigest()

    def replace(self, *, fixed: Mapping[str, Any] | None = None, axes: Mapping[str, Any] | None = None,
                options: Mapping[str, Any] | None = None, kind: str | None = None) -> "SweepSpec":
        """A copy with some fixed values, axes or options changed (validated again).
        A name given in ``fixed`` stops being an axis and vice versa."""
        new_axes = {a.name: a for a in self.axes}
        new_fixed = dict(self.fixed)
        for name, value in (fixed or {}).items():
            new_axes.pop(name, None)
            new_fixed[name] = value
        for name, value in (axes or {}).items():
            new_fixed.pop(name, None)
            new_axes[name] = make_axis(name, value)
        kind = kind or self.kind
        allowed = LEG_PARAMETERS[kind] + GAIT_PARAMETERS + GROUND_PARAMETERS
        new_fixed = {k: v for k, v in new_fixed.items() if k in allowed}
        merged = {**self.option_values, **(options or {})}
        if options and "form" in options and "w_omega" not in options:
            merged["w_omega"] = None  # the form's own default weight (signed -1, literal +1)
        return SweepSpec.create(kind, fixed=new_fixed, axes=list(new_axes.values()), options=merged)

    # ---- points ----
    def point(self, index: Sequence[int]) -> dict[str, Any]:
        """Every parameter at one grid index (flat names)."""
        values = dict(self.fixed)
        for axis, i in zip(self.axes, index):
            values[axis.name] = axis.values[int(i)]
        return values

    def validate(self) -> None:
        """Build the leg, ground and gait at every corner of the grid (every
        combination of each axis's extreme values; with more than 10 axes, each axis's
        extremes with the others at their first value) and let their ValueErrors
        speak, prefixed with the grid point."""
        extremes = [sorted({0, len(a.values) - 1, int(np.argmin(a.values)), int(np.argmax(a.values))})
                    for a in self.axes]
        if len(self.axes) <= 10:
            corners: Iterable = itertools.product(*extremes)
        else:
            corners = [tuple(e if j == k else 0 for j in range(len(self.axes)))
                       for k, ext in enumerate(extremes) for e in ext]
        for index in corners:
            values = self.point(index)
            try:
                build_leg(self.kind, values)
                build_ground(values)
                check.positive("height", values["height"])
                check.non_negative("speed", values["speed"])
            except ValueError as error:
                where = ", ".join(f"{a.name}={values[a.name]:g}" for a in self.axes)
                raise ValueError(f"{error}" + (f" (at the grid corner {where})" if where else "")) from None


def load_spec(path) -> SweepSpec:
    """A spec from a TOML file; a missing file or bad TOML is a ValueError too."""
    import tomllib

    try:
        with open(path, "rb") as handle:
            data = tomllib.load(handle)
    except FileNotFoundError:
        raise ValueError(f"spec file {str(path)!r} does not exist") from None
    except tomllib.TOMLDecodeError as error:
        raise ValueError(f"spec file {str(path)!r} is not valid TOML: {error}") from None
    return SweepSpec.from_dict(data)


def _tolerances():
    from ..stride_map import DEFAULT_TOLERANCES

    return DEFAULT_TOLERANCES


def build_leg(kind: str, values: Mapping[str, Any]):
    """The leg object of one point (flat names)."""
    from ..model import make_leg

    names = LEG_PARAMETERS[kind]
    params = {k: values[k] for k in names if k not in ("p1", "p2")}
    if kind == "linear-knee":
        params["attachment"] = (values["p1"], values["p2"])
    return make_leg(kind, **params)


def build_ground(values: Mapping[str, Any]):
    from ..model import Ground

    return Ground(stiffness_ratio=values["ground_stiffness_ratio"], damping_ratio=values["ground_damping_ratio"],
                  storage=values["ground_storage"])


# ---------------------------------------------------------------- computing points
def point_rows(spec: SweepSpec, values_list: Sequence[Mapping[str, Any]]) -> tuple[np.ndarray, np.ndarray,
                                                                                    np.ndarray, list]:
    """(params, speeds, heights, storages) for a list of points. Legs and grounds are
    built through ``segslip.legs`` (the same packing as ``fixed_point``)."""
    from ..stride_map import core_parameters

    tolerances = _tolerances()
    rows = np.empty((len(values_list), core.N_PARAMS))
    speeds = np.empty(len(values_list))
    heights = np.empty(len(values_list))
    storages = []
    cache: dict = {}
    leg_names = LEG_PARAMETERS[spec.kind] + ("ground_stiffness_ratio", "ground_damping_ratio", "ground_storage")
    for i, values in enumerate(values_list):
        key = tuple(values[k] for k in leg_names)
        row = cache.get(key)
        if row is None:
            row = core_parameters(build_leg(spec.kind, values), build_ground(values), tolerances, sensitivity=True)
            cache[key] = row
        rows[i] = row
        speeds[i] = values["speed"]
        heights[i] = values["height"]
        storages.append(values["ground_storage"])
    return rows, speeds, heights, storages


def solve_points(rows: np.ndarray, speeds: np.ndarray, heights: np.ndarray, storage_lost: np.ndarray,
                 omega_at: str, omega_units: str) -> dict[str, np.ndarray]:
    """Fixed points of many rows (serial compiled kernel; each row on its own) and the
    stored outputs (``OUTPUTS`` except the performance index)."""
    from ..gaits import fixed_point_batch

    result = fixed_point_batch(rows, speeds, heights, parallel=False, scan_points=SCAN_POINTS,
                               boundary_steps=BOUNDARY_STEPS)
    return outputs_from_batch(rows, result, storage_lost, omega_at, omega_units)


def outputs_from_batch(rows, result, storage_lost, omega_at: str, omega_units: str) -> dict[str, np.ndarray]:
    """Stored outputs from ``fixed_point_batch`` results (docs/model.md eqs. 13-18)."""
    status = result["status"].astype(np.int16)
    ok = status == st.OK
    out = result["stride_out"]

    def slot(index):
        return np.where(ok, out[:, index], np.nan)

    data: dict[str, np.ndarray] = {"status": status}
    data["touchdown_angle_deg"] = np.where(ok, np.degrees(result["touchdown_angle"]), np.nan)
    data["apex_height"] = slot(st.O_APEX_HEIGHT)
    data["apex_speed"] = slot(st.O_APEX_SPEED)
    data["eigenvalue"] = np.where(ok, result["eigenvalue"], np.nan)
    data["stable"] = ok & (np.abs(np.nan_to_num(result["eigenvalue"], nan=2.0)) < 1.0)
    data["residual"] = np.where(ok, result["residual"], np.nan)
    data["iterations"] = result["iterations"].astype(np.int32)
    data["evaluations"] = result["evaluations"].astype(np.int32)
    data["n_solutions"] = result["n_solutions"].astype(np.int16)
    for name, index in (("fall_time", st.O_FALL_TIME), ("stance_time", st.O_STANCE_TIME),
                        ("rise_time", st.O_RISE_TIME), ("stride_time", st.O_STRIDE_TIME),
                        ("stride_length", st.O_STRIDE_LENGTH), ("mean_speed", st.O_MEAN_SPEED),
                        ("peak_force", st.O_PEAK_FORCE), ("min_leg_length", st.O_MIN_LENGTH),
                        ("leg_loss", st.O_LEG_LOSS), ("ground_damping_loss", st.O_GROUND_DAMPING_LOSS),
                        ("ground_stored", st.O_GROUND_STORED), ("ground_work", st.O_GROUND_WORK),
                        ("stance_mobility_integral", st.O_MOBILITY_INTEGRAL)):
        data[name] = slot(index)
    data["min_knee_angle_deg"] = np.degrees(slot(st.O_MIN_KNEE_ANGLE))
    # the same arithmetic as segslip.stride.result_from_core (eq. 15 storage option, eq. 17)
    data["ground_loss"] = np.where(storage_lost, data["ground_damping_loss"] + data["ground_stored"],
                                   data["ground_damping_loss"] + 0.0)
    data["cost_of_locomotion"] = (data["leg_loss"] + data["ground_loss"]) / data["stride_length"]
    knee = rows[:, core.P_KIND] != core.STRAIGHT
    data["thigh_length"] = np.where(knee, rows[:, core.P_THIGH], np.nan)
    data["shank_length"] = np.where(knee, rows[:, core.P_SHANK], np.nan)
    if not np.any(knee):  # straight legs carry no knee angle
        data["min_knee_angle_deg"] = np.full(status.shape, np.nan)
    data["mobility"] = mobility_from(data, rows[:, core.P_REST_KNEE], omega_at, omega_units)
    return data


# ------------------------------------------------------------------ chunking
def chunk_shape_for(shape: Sequence[int], chunk_size: int) -> tuple[int, ...]:
    """Chunk shape of about ``chunk_size`` points: trailing axes whole while they fit,
    then a slab of the next axis, leading axes 1."""
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)) or chunk_size < 1:
        raise ValueError(f"chunk_size must be an integer >= 1, got {chunk_size!r}")
    chunks = [1] * len(shape)
    room = int(chunk_size)
    for k in range(len(shape) - 1, -1, -1):
        take = max(1, min(shape[k], room))
        chunks[k] = take
        if take < shape[k]:
            break
        room //= shape[k]
        if room < 1:
            break
    return tuple(chunks)


def chunk_blocks(shape: Sequence[int], chunks: Sequence[int]) -> list[tuple[tuple[int, ...], tuple[slice, ...]]]:
    """Every chunk as (block index, slices), in C order."""
    counts = [math.ceil(n / c) for n, c in zip(shape, chunks)]
    blocks = []
    for index in itertools.product(*[range(c) for c in counts]):
        slices = tuple(slice(i * c, min((i + 1) * c, n)) for i, c, n in zip(index, chunks, shape))
        blocks.append((tuple(index), slices))
    return blocks


def compute_block(spec: SweepSpec, slices: Sequence[slice]) -> dict[str, np.ndarray]:
    """Outputs of the points of one block of the grid (arrays shaped like the block);
    the unit of work sent to a process or a Dask worker."""
    delay = float(os.environ.get("SEGSLIP_TEST_CHUNK_DELAY", "0") or 0)  # test-only: widen the kill window
    ranges = [range(s.start, s.stop) for s in slices]
    block_shape = tuple(len(r) for r in ranges)
    points = [spec.point(index) for index in itertools.product(*ranges)]
    rows, speeds, heights, storages = point_rows(spec, points)
    opts = spec.option_values
    data = solve_points(rows, speeds, heights, np.array([s == "lost" for s in storages]), opts["omega_at"],
                        opts["omega_units"])
    if delay > 0:
        time.sleep(delay)
    return {name: values.reshape(block_shape) for name, values in data.items()}


def limit_threads() -> None:
    """Worker initialiser: one numba thread per worker process, so N workers use N cores
    (the chunks run the serial kernel anyway; this also caps any parallel numba code)."""
    os.environ["OMP_NUM_THREADS"] = "1"
    try:
        import numba

        numba.set_num_threads(1)
    except Exception:  # pragma: no cover - threading layer not initialisable
        pass


def _work(args):
    spec, block_index, slices = args
    return block_index, slices, compute_block(spec, slices)


# --------------------------------------------------------------- execution
class _Progress:
    """A rich progress bar on stderr when it is a terminal; silent otherwise."""

    def __init__(self, total: int, label: str, enabled: bool | None) -> None:
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self._bar = None
        if self.enabled:
            from rich.console import Console
            from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn,
                                       TimeRemainingColumn)

            class _Rate(TextColumn):
                def render(self, task):  # points per second
                    speed = task.finished_speed or task.speed
                    from rich.text import Text

                    return Text(f"{speed:,.0f} pt/s" if speed else "- pt/s")

            self._bar = Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                                 _Rate(""), TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
                                 console=Console(stderr=True), transient=False)
            self._bar.start()
            self._task = self._bar.add_task(label, total=total)

    def advance(self, n: int) -> None:
        if self._bar is not None:
            self._bar.advance(self._task, n)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()


@dataclass
class SweepRun:
    """What a run did: the dataset, counts by status, chunks computed and skipped."""

    dataset: Any
    counts: dict
    chunks_computed: int
    chunks_skipped: int
    points_computed: int
    seconds: float
    backend: str

    def summary(self) -> str:
        counts = ", ".join(f"{n} {name}" for name, n in self.counts.items())
        rate = self.points_computed / self.seconds if self.seconds > 0 else float("nan")
        return (f"{self.points_computed} points computed in {self.seconds:.2f} s ({rate:,.0f} points/s, "
                f"{self.backend}; {self.chunks_computed} chunks computed, {self.chunks_skipped} already done); "
                f"status: {counts}")


def status_counts(status: np.ndarray) -> dict[str, int]:
    from ..model import Status

    codes, numbers = np.unique(np.asarray(status), return_counts=True)
    out = {}
    for code, n in zip(codes, numbers):
        name = "not computed" if int(code) == INT_FILL else Status.from_code(int(code)).value
        out[name] = int(n)
    return out


def _iter_local(tasks, workers: int, executor=None):
    if executor is not None:
        futures = [executor.submit(_work, t) for t in tasks]
        from concurrent.futures import as_completed

        for future in as_completed(futures):
            yield future.result()
        return
    if workers <= 1 or len(tasks) <= 1:
        for task in tasks:
            yield _work(task)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context(method),
                             initializer=limit_threads) as pool:
        futures = [pool.submit(_work, t) for t in tasks]
        try:
            for future in as_completed(futures):
                yield future.result()
        except BaseException:
            for future in futures:
                future.cancel()
            raise


def _iter_dask(tasks, client, show_progress: bool):
    from distributed import as_completed

    if show_progress:
        link = getattr(client, "dashboard_link", None)
        if link:
            print(f"segslip: Dask dashboard at {link}", file=sys.stderr)
    futures = client.map(_work, tasks, pure=False)
    for future in as_completed(futures):
        yield future.result()


def local_workers(workers: int | None) -> int:
    if workers is None:
        return max(1, os.cpu_count() or 1)
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    return int(workers)


def run_sweep(spec: SweepSpec, out=None, *, workers: int | None = None, chunk_size: int = DEFAULT_CHUNK_SIZE,
              resume: bool = False, overwrite: bool = False, client=None, progress: bool | None = None,
              executor=None) -> SweepRun:
    """Run a sweep; returns a ``SweepRun`` whose ``dataset`` is the xarray Dataset.

    ``out``: a Zarr store path (each chunk written when it finishes, with a completion
    marker written after its data is durable; ``resume=True`` computes only the
    missing chunks of a store made from the same spec) or None (in memory).
    ``client``: a ``distributed.Client`` to run the chunks on a Dask cluster; otherwise
    ``workers`` local processes (default: all cores; 1 runs in this process) or an
    existing ``executor`` (``concurrent.futures``). ``progress``: None = a live bar
    only when stderr is a terminal."""
    from ._store import SweepStore

    if not isinstance(spec, SweepSpec):
        raise ValueError(f"spec must be a segslip.sweep.SweepSpec, got {spec!r}")
    start = time.perf_counter()
    shape = spec.shape
    store = None
    if out is not None:
        if resume:
            store = SweepStore.open_for_resume(out, spec, chunk_shape_for(shape, chunk_size))
        else:
            store = SweepStore.create(out, spec, chunk_shape_for(shape, chunk_size), overwrite=overwrite)
        chunks = store.chunk_shape
    else:
        chunks = chunk_shape_for(shape, chunk_size)
    blocks = chunk_blocks(shape, chunks)
    done = store.done_chunks() if store is not None else set()
    tasks = [(spec, index, slices) for index, slices in blocks if index not in done]
    arrays = None
    if store is None:
        arrays = {name: np.full(shape, INT_FILL if "int" in d else (False if d == "bool" else np.nan), dtype=d)
                  for name, (d, _, _) in OUTPUTS.items()}
    n_points = sum(int(np.prod([s.stop - s.start for s in t[2]])) for t in tasks)
    bar = _Progress(n_points, "sweep", progress)
    backend = "dask" if client is not None else ("executor" if executor is not None else
                                                 f"local x{min(local_workers(workers), max(len(tasks), 1))}")
    try:
        iterator = (_iter_dask(tasks, client, bar.enabled) if client is not None
                    else _iter_local(tasks, local_workers(workers), executor))
        for block_index, slices, data in iterator:
            if store is not None:
                store.write_chunk(block_index, slices, data)
            else:
                for name, values in data.items():
                    arrays[name][slices] = values
            bar.advance(int(np.prod([s.stop - s.start for s in slices])))
    finally:
        bar.close()
    opts = spec.option_values
    if store is not None:
        dataset = store.finalize(lambda ds: performance_index_array(
            ds["cost_of_locomotion"], ds["mobility"], opts["w_e"], opts["w_omega"], opts["form"]))
    else:
        arrays["performance_index"] = performance_index_array(arrays["cost_of_locomotion"], arrays["mobility"],
                                                              opts["w_e"], opts["w_omega"], opts["form"])
        dataset = make_dataset(spec, arrays)
    seconds = time.perf_counter() - start
    return SweepRun(dataset, status_counts(dataset["status"].values), len(tasks), len(blocks) - len(tasks),
                    n_points, seconds, backend)


def dataset_attributes(spec: SweepSpec) -> dict:
    """Store attributes: the full spec, every option, the package version, the status
    table (JSON strings, so any Zarr/netCDF reader keeps them)."""
    from .._version import __version__
    from ..model import Status

    options = spec.option_values
    return {
        "title": f"segslip sweep ({spec.kind} leg)",
        "spec": spec.canonical_json(),
        "spec_hash": spec.spec_hash(),
        "options": json.dumps({**options, "normalization": spec.fixed_values.get("normalization"),
                               "damping": spec.fixed_values.get("damping"),
                               "ground_storage": spec.fixed_values.get("ground_storage"),
                               "pi_formula": "PI = w_omega*omega/max(omega) + w_e*e*/min(e*), least is best"},
                              sort_keys=True),
        "segslip_version": __version__,
        "status_table": json.dumps({str(k): v for k, v in Status.table().items()}),
        "model": "docs/model.md (passive fixed point, losses eqs. 13-17, mobility eq. 18, index eq. 19)",
    }


AXIS_UNITS = {"knee_angle": "deg", "speed": "sqrt(g l0)", "height": "l0"}


def coordinates(spec: SweepSpec) -> dict:
    return {a.name: (a.name, np.asarray(a.values, dtype=float), {"units": AXIS_UNITS.get(a.name, ""),
                                                                  "scale": a.scale}) for a in spec.axes}


def make_dataset(spec: SweepSpec, arrays: Mapping[str, np.ndarray]):
    import xarray as xr

    dims = spec.axis_names
    variables = {name: (dims, np.asarray(arrays[name]), {"long_name": OUTPUTS[name][1], "units": OUTPUTS[name][2]})
                 for name in OUTPUTS}
    return xr.Dataset(variables, coords=coordinates(spec), attrs=dataset_attributes(spec))


# ------------------------------------------------------------- optimiser
@dataclass(frozen=True)
class OptimumResult:
    """The optimum of a spec's objective: the best grid cell and the refined point."""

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
        return dataclasses.asdict(self)


OBJECTIVES = ("performance_index", "cost_of_locomotion")


def _finite_or_none(value) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def refine_optimum(spec: SweepSpec, dataset, objective: str = "performance_index", *,
                   xatol: float = 1e-4, fatol: float = 1e-9, max_evaluations: int = 400) -> OptimumResult:
    """Refine the best cell of a finished sweep with a bounded continuous optimiser
    (``scipy.optimize.minimize``, Nelder-Mead with bounds: derivative-free, so failed
    points are simply worse than any gait). Bounds are each axis's range (log axes are
    searched in log space); the index uses the sweep's own min(e*) and max(omega) as
    its normalisers (eq. 19 over the grid), so the refined PI is comparable with the map.
    Each evaluation is one fixed point through the same compiled solver."""
    from scipy.optimize import minimize

    check.choice("objective", objective, OBJECTIVES)
    opts = spec.option_values
    values = np.asarray(dataset[objective].values, dtype=float)
    grid_points = int(values.size)
    if not np.any(np.isfinite(values)):
        return OptimumResult(objective, {}, None, None, None, {}, None, 0, grid_points, [], False,
                             "no grid point has a finite objective", opts)
    best = np.unravel_index(int(np.nanargmin(values)), values.shape)
    grid_parameters = {a.name: a.values[i] for a, i in zip(spec.axes, best)}
    usable = np.isfinite(dataset["cost_of_locomotion"].values) & np.isfinite(dataset["mobility"].values)
    min_cost = float(np.min(dataset["cost_of_locomotion"].values[usable])) if usable.any() else math.nan
    max_omega = float(np.max(dataset["mobility"].values[usable])) if usable.any() else math.nan
    axes = [a for a in spec.axes if len(a.values) > 1]
    logs = [a.scale == "log" for a in axes]
    lows = np.array([math.log(min(a.values)) if lg else min(a.values) for a, lg in zip(axes, logs)])
    highs = np.array([math.log(max(a.values)) if lg else max(a.values) for a, lg in zip(axes, logs)])
    span = np.where(highs > lows, highs - lows, 1.0)
    counter = {"n": 0}
    cache: dict = {}

    def point_of(z) -> dict:
        raw = lows + np.clip(z, 0.0, 1.0) * span
        values_ = {a.name: (math.exp(v) if lg else float(v)) for a, lg, v in zip(axes, logs, raw)}
        point = spec.point(best)
        point.update(values_)
        return point

    def evaluate(z) -> dict:
        key = tuple(np.round(np.asarray(z, dtype=float), 15))
        if key in cache:
            return cache[key]
        point = point_of(z)
        rows, speeds, heights, storages = point_rows(spec, [point])
        data = solve_points(rows, speeds, heights, np.array([storages[0] == "lost"]), opts["omega_at"],
                            opts["omega_units"])
        counter["n"] += 1
        cost = float(data["cost_of_locomotion"][0])
        omega = float(data["mobility"][0])
        if objective == "cost_of_locomotion":
            value = cost
        else:
            value = opts["w_omega"] * omega / max_omega + opts["w_e"] * cost / min_cost
        cache[key] = {"value": value, "cost": cost, "omega": omega, "point": point}
        return cache[key]

    def scalar(z):
        value = evaluate(z)["value"]
        return value if math.isfinite(value) else 1e6  # a failed design is worse than any gait

    z0 = np.array([((math.log(grid_parameters[a.name]) if lg else grid_parameters[a.name]) - lo) / sp
                   for a, lg, lo, sp in zip(axes, logs, lows, span)])
    if not axes:
        found = evaluate(z0)
        z_best, converged, message = z0, True, "no axis to optimise"
    else:
        simplex_step = np.array([min(0.5, 1.5 / max(len(a.values) - 1, 1)) for a in axes])
        initial = [z0]
        for k in range(len(axes)):
            z = z0.copy()
            z[k] = z[k] + simplex_step[k] if z[k] + simplex_step[k] <= 1.0 else z[k] - simplex_step[k]
            initial.append(z)
        result = minimize(scalar, z0, method="Nelder-Mead", bounds=[(0.0, 1.0)] * len(axes),
                          options={"xatol": xatol, "fatol": fatol, "maxfev": max_evaluations,
                                   "initial_simplex": np.array(initial)})
        z_best = np.clip(result.x, 0.0, 1.0)
        converged, message = bool(result.success), str(result.message)
        found = evaluate(z_best)
        grid_value = float(values[best])
        if not (math.isfinite(found["value"]) and found["value"] <= grid_value):
            z_best, found = z0, evaluate(z0)  # never report worse than the best cell
    parameters = {a.name: found["point"][a.name] for a in axes}
    edge = [a.name for a, z in zip(axes, z_best) if z <= 1e-3 or z >= 1.0 - 1e-3]
    return OptimumResult(objective, parameters, _finite_or_none(found["value"]), _finite_or_none(found["cost"]),
                         _finite_or_none(found["omega"]), grid_parameters, _finite_or_none(values[best]),
                         counter["n"], grid_points, edge, converged, message,
                         {**opts, "min_cost_of_grid": min_cost, "max_mobility_of_grid": max_omega})


def optimize(spec: SweepSpec, objective: str = "performance_index", *, workers: int | None = None,
             chunk_size: int = DEFAULT_CHUNK_SIZE, client=None, progress: bool | None = False) -> OptimumResult:
    """The bounded continuous optimum of a spec: its grid is swept (the start point and
    the index's normalisers), then the best cell is refined (``refine_optimum``).
    ``fixed_points`` counts the optimiser's fixed points, ``grid_points`` the sweep's."""
    check.choice("objective", objective, OBJECTIVES)
    run = run_sweep(spec, None, workers=workers, chunk_size=chunk_size, client=client, progress=progress)
    return refine_optimum(spec, run.dataset, objective)


def rest_knee_angles(spec: SweepSpec, dataset) -> np.ndarray:
    """phi0 [rad] at every grid point (from the knee_angle axis or its fixed value)."""
    shape = spec.shape
    if spec.kind == "straight":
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
    w_omega, form): mobility and the performance index are recomputed from the stored
    outputs (no fixed point is solved again); the dynamics options (damping,
    normalisation) need a new sweep."""
    new_spec = spec.replace(options=options)
    opts = new_spec.option_values
    data = {name: dataset[name].values for name in ("status", "thigh_length", "shank_length", "min_leg_length",
                                                    "stance_mobility_integral", "stance_time")}
    mobility = mobility_from(data, rest_knee_angles(spec, dataset), opts["omega_at"], opts["omega_units"])
    index = performance_index_array(dataset["cost_of_locomotion"].values, mobility, opts["w_e"], opts["w_omega"],
                                    opts["form"])
    new = dataset.copy()
    new["mobility"] = (dataset["mobility"].dims, mobility, dataset["mobility"].attrs)
    new["performance_index"] = (dataset["performance_index"].dims, index, dataset["performance_index"].attrs)
    new.attrs = dataset_attributes(new_spec)
    return new_spec, new
