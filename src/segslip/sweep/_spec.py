"""The sweep spec: axes, fixed settings and index options, validated up front.

A sweep evaluates the passive fixed point (docs/model.md "Return map and fixed points")
at every point of a grid over any numeric leg, gait or ground setting. Every name,
default and valid range comes from ``segslip.model.options`` (one declaration per
setting); an error in a TOML spec names the key as written, e.g. ``[leg] damping_ratio``
or ``[axes] knee_angle``.

The TOML form (every key optional)::

    [leg]
    kind = "linear-knee"          # straight | linear-knee | rotational-knee
    stiffness = 20.0
    attachment = [0.3, 0.6]       # or p1 = 0.3, p2 = 0.6
    damping_ratio = 0.1
    normalization = "touchdown"   # touchdown | knee
    damping = "reflected"         # reflected | knee | direct (with damper = ...)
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
    require_stable = false        # rank only self-stable designs (docs/model.md "Stability in design")
    stability_margin = 0.0        # with require_stable: |eigenvalue| <= 1 - margin
    stable_window = false         # also store stable_window_deg (optional outputs: OPTIONAL_OUTPUTS)
    internal_loads = false        # also store peak_knee_torque, peak_thigh_axial, peak_shank_axial
    robustness = false            # also store max_step_down, max_step_up, viability_measure, viable_fraction
    robustness_heights = 60       # with robustness: the viability grid's apex heights
    robustness_angles = 81        # ... and touchdown angles over [-10, 70] deg
    [constraints]                 # limits a ranked design must meet (segslip.sweep.CONSTRAINTS)
    max_knee_torque_nm = 40.0     # or max_knee_torque [m g l0]; SI twins need the [robot]
    min_step_down = 0.02          # survive this step down [l0] (or min_step_down_m [m])
    [axes]                        # any numeric setting by its name
    segment_ratio = { start = 0.4, stop = 2.5, num = 40, scale = "log" }
    knee_angle = { start = 60, stop = 170, num = 45 }
    # or a list: damping_ratio = [0.05, 0.1, 0.2]

Limits, checked before any value is converted or any file written: at most
``MAX_AXIS_VALUES`` (10^5) values per axis (a range's ``num`` or a list's length; the
store records every axis value in its metadata), at most ``max_grid_points()`` (10^7,
or ``SEGSLIP_MAX_GRID_POINTS``) grid points, and a spec file of at most
``MAX_SPEC_BYTES`` (8 MiB).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import tomllib
import warnings
from dataclasses import dataclass
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from ..cost import performance_index
from ..model import Robot, build_ground, build_leg, options
from ..model import validate as check
from ..model.units import model_values, robot_from_settings
from ..stride_map import DEFAULT_TOLERANCES
from ._constraints import CONSTRAINT_SETTINGS, check_given, limits
from ._outputs import outputs_for

_settings = options  # the module, under a name the parameter ``options`` of create() does not hide

SCALES = ("linear", "log")
#: solver settings of every sweep (recorded in the store; part of the spec hash)
SCAN_POINTS = 16
BOUNDARY_STEPS = 10
#: the largest grid a spec may describe, unless SEGSLIP_MAX_GRID_POINTS says otherwise
MAX_GRID_POINTS = 10_000_000
MAX_POINTS_VARIABLE = "SEGSLIP_MAX_GRID_POINTS"
#: the most values one axis may have (a range's ``num``, a list's length): the spec, with
#: every axis value, is recorded as JSON in the store's metadata and hashed, so one axis
#: of 10^7 values would write hundreds of MB of metadata before the first chunk; 10^5
#: values resolve a setting's range to 1e-5 of its width. Checked before any value is
#: converted; not raised by SEGSLIP_MAX_GRID_POINTS.
MAX_AXIS_VALUES = 100_000
#: the largest spec file ``load_spec`` parses: a spec within the limits above is at most a
#: few MB (one axis of 10^5 values written out, about 25 bytes each), while parsing TOML
#: costs about 2 s per MB, so a bigger file is refused before it is read
MAX_SPEC_BYTES = 8 * 2**20

GAIT_SETTINGS = ("speed", "height")
GROUND_SETTINGS = ("ground_stiffness_ratio", "ground_damping_ratio", "ground_storage")
INDEX_SETTINGS = ("omega_at", "omega_units", "w_e", "w_omega", "form", "cost", "require_stable", "stability_margin")
#: the optional-output requests (settings of group ``outputs``), also in ``[options]``
OUTPUT_SETTINGS = tuple(s.name for s in options.SETTINGS.values() if s.group == "outputs")
#: the actuated gait's settings (group ``actuator``), also in ``[options]``; they shape the
#: ``actuated`` outputs
ACTUATOR_SETTINGS = tuple(s.name for s in options.SETTINGS.values() if s.group == "actuator")
SPEC_OPTIONS = INDEX_SETTINGS + OUTPUT_SETTINGS + ACTUATOR_SETTINGS
#: the touchdown-angle scan of the ``stable_window_deg`` output: the defaults of
#: ``segslip.stability_windows`` (angles [deg], step [deg], apex-height scan points)
WINDOW_SCAN = {"angles": (1.0, 89.0), "step": 0.5, "scan_points": 121}
#: the robustness outputs' fixed settings (docs/model.md "Robustness in design"): those of
#: ``segslip.robustness`` (strides after the step, bisection resolution and search range of a
#: step [l0]) and the touchdown angles [deg] the viability grid spans
#: (``robustness_angles`` of them; ``robustness_heights`` apex heights over the feasible range)
ROBUSTNESS_SCAN = {"strides": 50, "step_tolerance": 1e-4, "step_down_limit": 5.0, "angles": (-10.0, 70.0)}
#: the settings of the robustness outputs' grid, which apply only with ``robustness``
ROBUSTNESS_GRID = ("robustness_heights", "robustness_angles")
SECTIONS = ("leg", "gait", "ground", "options", "constraints", "axes", "robot")
#: the gait in SI (``[gait] speed_mps``, ``height_m``; with a ``[robot]`` only)
SI_GAIT_SETTINGS = tuple(options.SI_GAIT)


def max_grid_points() -> int:
    """The grid-size limit: ``MAX_GRID_POINTS``, or the environment variable
    ``SEGSLIP_MAX_GRID_POINTS`` when set (a positive integer).

    Returns
    -------
    int
        Largest number of grid points a spec may have.

    Examples
    --------
    >>> max_grid_points() >= 1
    True
    """
    text = os.environ.get(MAX_POINTS_VARIABLE)
    if not text:
        return MAX_GRID_POINTS
    try:
        limit = int(text)
    except ValueError:
        limit = 0
    if limit < 1:
        raise ValueError(f"{MAX_POINTS_VARIABLE} must be a positive integer, got {text!r}")
    return limit


def _check_axis_length(length: int, label: str, counted: bool = True) -> None:
    """Refuse an axis above ``MAX_AXIS_VALUES`` (``counted``: ``length`` is the axis's own
    length; otherwise only that it has more than the limit)."""
    if length > MAX_AXIS_VALUES:
        raise ValueError(f"{label} has {f'{length:,}' if counted else f'more than {MAX_AXIS_VALUES:,}'} values, "
                         f"above the limit of {MAX_AXIS_VALUES:,} values per axis (every axis value is recorded "
                         "in the store's metadata): use fewer values, or split the axis over several sweeps")


def _check_size(size: int, what: str) -> None:
    limit = max_grid_points()
    if size > limit:
        raise ValueError(f"{what} has {size:,} points, above the limit of {limit:,} grid points; split the sweep, "
                         f"or raise the limit with the environment variable {MAX_POINTS_VARIABLE}=N")


def kind_settings(kind: str) -> tuple[str, ...]:
    """Names a spec of this leg kind may fix or sweep: the kind's leg settings, the gait's
    speed and height, and the ground's settings (``segslip.model.options``)."""
    return options.leg_settings(kind) + GAIT_SETTINGS + GROUND_SETTINGS


def _numeric(name: str) -> bool:
    return options.SETTINGS[name].kind == "real"


# --------------------------------------------------------------------------- axes
@dataclass(frozen=True)
class Axis:
    """One sweep axis: a setting's name and its grid values.

    Parameters
    ----------
    name : str
        A numeric setting of ``segslip.model.options``.
    values : tuple of float
        The grid values (distinct; ascending for a range, as listed otherwise).
    scale : str
        How they were spaced: ``linear``, ``log`` or ``list``.

    Examples
    --------
    >>> make_axis("knee_angle", {"start": 90, "stop": 120, "num": 3}).values
    (90.0, 105.0, 120.0)
    """

    name: str
    values: tuple[float, ...]
    scale: str = "list"

    def to_dict(self) -> dict:
        """``{"values": [...], "scale": ...}`` (the canonical form)."""
        return {"values": list(self.values), "scale": self.scale}


def _range_values(label: str, definition: Mapping[str, Any]) -> tuple[np.ndarray, str]:
    unknown = set(definition) - {"start", "stop", "num", "scale"}
    if unknown:
        raise ValueError(f"{label}: unknown key(s) {sorted(unknown)} (valid: start, stop, num, scale)")
    missing = {"start", "stop", "num"} - set(definition)
    if missing:
        raise ValueError(f"{label}: missing {sorted(missing)} (a range needs start, stop, num)")
    start = options.real_number(f"{label} start", definition["start"])
    stop = options.real_number(f"{label} stop", definition["stop"])
    num = definition["num"]
    if isinstance(num, bool) or not isinstance(num, (int, np.integer)) or num < 1:
        raise ValueError(f"{label}: num must be an integer >= 1, got {num!r}")
    _check_axis_length(int(num), f"{label} (num = {int(num):,})")  # before any array is allocated
    _check_size(int(num), f"{label} (num = {int(num):,})")
    scale = definition.get("scale", "linear")
    if scale not in SCALES:
        raise ValueError(f"{label} scale must be one of {', '.join(map(repr, SCALES))}; got {scale!r}")
    if num > 1 and start == stop:
        raise ValueError(f"{label}: empty range (start = stop = {start:g} with num = {num})")
    if scale == "log":
        if start <= 0.0 or stop <= 0.0:
            raise ValueError(f"{label}: a log scale needs start and stop > 0, got {start:g}, {stop:g}")
        return np.geomspace(start, stop, int(num)), scale
    return np.linspace(start, stop, int(num)), scale


def make_axis(name: str, definition: Any, typed: str | None = None) -> Axis:
    """An axis from a range table ``{start, stop, num, scale}`` or a list of values.

    Parameters
    ----------
    name : str
        The setting swept.
    definition : mapping or sequence of float or Axis
        The range table, the values, or an existing axis.
    typed : str, optional
        What the user typed (e.g. ``[axes] knee_angle``), named in errors.

    Returns
    -------
    Axis
        Every value checked against the setting's valid range.

    Raises
    ------
    ValueError
        A malformed axis, a value out of range or more than ``MAX_AXIS_VALUES`` values
        (counted before any value is converted), naming ``typed``.

    Examples
    --------
    >>> make_axis("damping_ratio", [0.05, 0.1]).scale
    'list'
    """
    if not isinstance(name, str):
        raise ValueError(f"name must be the name of a setting (a str), got {name!r}")
    label = typed or f"axis {name}"
    if isinstance(definition, Axis):
        values, scale = np.asarray(definition.values, dtype=float), definition.scale
    elif isinstance(definition, Mapping):
        values, scale = _range_values(label, definition)
    elif isinstance(definition, (str, bytes)) or not isinstance(definition, Iterable):
        raise ValueError(f"{label}: give a list of values or a table {{start, stop, num, scale}}, "
                         f"got {definition!r}")
    else:
        if hasattr(definition, "__len__"):  # a list or an array: counted without a copy
            _check_axis_length(len(definition), label)
        items = list(itertools.islice(definition, MAX_AXIS_VALUES + 1))
        _check_axis_length(len(items), label, counted=False)
        _check_size(len(items), label)
        if not items:
            raise ValueError(f"{label}: empty list of values")
        values = np.array([options.real_number(f"{label} value", v) for v in items])
        if len(set(values.tolist())) != len(values):
            raise ValueError(f"{label}: repeated values in {values.tolist()}")
        scale = "list"
    if name in options.SETTINGS and _numeric(name):
        for value in (values.min(), values.max()):  # the extremes decide the range check
            options.check(name, float(value), typed=label)
    return Axis(name, tuple(float(v) for v in values), scale)


def _plain(value):
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    return value


# --------------------------------------------------------------------------- the spec
def step_threshold(spec) -> float | None:
    """The spec's ``min_step_down`` in leg lengths: as given, or ``min_step_down_m`` over
    the robot's leg length; None when the spec sets neither (docs/model.md "Robustness in
    design").

    Examples
    --------
    >>> spec = SweepSpec.create(options={"min_step_down_m": 0.01}, robot={"mass": 20.0, "leg_length": 0.5,
    ...                                                                  "leg_stiffness": 7848.0})
    >>> step_threshold(spec)
    0.02
    """
    return next((limit.value for limit in limits(spec) if limit.name == "min_step_down"), None)


def _index_options(given: Mapping[str, Any], typed: Mapping[str, str], robot=None) -> dict[str, Any]:
    """The performance-index options (docs/model.md "Mobility and performance index",
    "Stability in design") and the optional-output requests, defaults filled in from
    ``segslip.model.options``, each validated."""
    unknown = sorted(set(given) - set(SPEC_OPTIONS) - set(CONSTRAINT_SETTINGS))
    if unknown:
        raise ValueError(f"unknown option(s) {unknown} (valid: {', '.join(SPEC_OPTIONS)}; constraints: "
                         f"{', '.join(CONSTRAINT_SETTINGS)})")
    chosen = {name: given.get(name, options.SETTINGS[name].default) for name in SPEC_OPTIONS}
    for name in ("omega_at", "omega_units", "form", "cost", "require_stable", "stability_margin", *OUTPUT_SETTINGS,
                 *ACTUATOR_SETTINGS):
        chosen[name] = options.check(name, chosen[name], typed=typed.get(name))
    # a constraint is recorded only when given (None: no limit), so a spec without one keeps its form
    for name in CONSTRAINT_SETTINGS:
        if given.get(name) is not None:
            chosen[name] = options.check(name, given[name], typed=typed.get(name))
    check_given(chosen, typed, robot)
    if chosen["stability_margin"] > 0.0 and not chosen["require_stable"]:
        margin = typed.get("stability_margin", "stability_margin")
        switch = typed.get("require_stable") or ("[options] require_stable" if margin.startswith("[options]")
                                                 else "require_stable")
        raise ValueError(f"{margin} = {chosen['stability_margin']:g} applies only with {switch} = true: give both")
    for name in ROBUSTNESS_GRID:
        # (a value equal to the default is no request: ``replace`` passes every option on)
        if (chosen[name] != options.SETTINGS[name].default and not chosen["robustness"]
                and chosen.get("min_viability_measure") is None):
            named = typed.get(name, name)
            switch = "[options] robustness" if named.startswith("[options]") else "robustness"
            raise ValueError(f"{named} = {chosen[name]} applies only with {switch} = true: give both")
    if chosen["w_omega"] is None:
        chosen["w_omega"] = -1.0 if chosen["form"] == "signed" else 1.0
    for name in ("w_e", "w_omega"):
        chosen[name] = options.check(name, chosen[name], typed=typed.get(name))
    performance_index([1.0], [1.0], chosen["w_e"], chosen["w_omega"], chosen["form"])  # its ValueError speaks
    return chosen


def _fixed_settings(kind: str, fixed: Mapping[str, Any], axis_names: Sequence[str],
                    typed: Mapping[str, str]) -> dict[str, Any]:
    """Every non-axis setting of the kind, defaults filled in, each validated by name."""
    allowed = kind_settings(kind)
    unknown = sorted(set(fixed) - set(allowed))
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown} for a {kind} leg (valid: {', '.join(allowed)})")
    for name in axis_names:
        if name in fixed:
            raise ValueError(f"{typed.get(name, name)} is both a fixed value and an axis; give it once")
    out = {}
    for name in allowed:
        if name in axis_names:
            continue
        value = fixed.get(name, options.SETTINGS[name].default)
        out[name] = None if value is None else options.check(name, value, typed=typed.get(name))
    return out


def _axis_items(axes) -> list:
    """(name, definition) pairs of ``axes``: a mapping of setting names to axes, or a
    sequence of Axis; anything else refused in one line."""
    if axes is None:
        return []
    if isinstance(axes, Mapping):
        return list(axes.items())
    if isinstance(axes, (str, bytes)) or not isinstance(axes, Iterable) or \
            not all(isinstance(axis, Axis) for axis in axes):
        raise ValueError("axes must be a mapping of setting names to values or ranges, or a sequence of "
                         f"segslip.sweep.Axis, got {axes!r}")
    return [(axis.name, axis) for axis in axes]


def _axes_of(kind: str, axes: Mapping[str, Any] | Sequence[Axis] | None,
             typed: Mapping[str, str]) -> list[Axis]:
    allowed = kind_settings(kind)
    items = _axis_items(axes)
    names = [name for name, _ in items]
    if len(set(names)) != len(names):
        raise ValueError(f"an axis is given twice: {names}")
    for name in names:
        label = typed.get(name, f"axis {name}")
        if name not in allowed:
            raise ValueError(f"unknown axis {name!r} for a {kind} leg (valid: "
                             f"{', '.join(n for n in allowed if _numeric(n))})")
        if not _numeric(name):
            raise ValueError(f"{label}: only numeric parameters can be axes (sweep {name} by running one spec "
                             "per choice)")
    axis_list = [make_axis(name, definition, typed.get(name)) for name, definition in items]
    _check_size(int(np.prod([len(a.values) for a in axis_list], dtype=object)) if axis_list else 1, "the grid")
    return axis_list


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: the leg kind, every fixed setting (defaults filled in), the
    axes (the grid is their product, last axis fastest) and the index options.

    Build one with ``SweepSpec.create``, ``SweepSpec.from_dict`` (the TOML layout) or
    ``load_spec(path)``; invalid input raises ValueError before any work starts.

    Parameters
    ----------
    kind : str
        Leg kind (``segslip.model.options.LEG_KINDS``).
    fixed : tuple of (str, object)
        Every non-axis setting of the kind, sorted by name.
    axes : tuple of Axis
        The swept settings, in order.
    options : tuple of (str, object)
        Performance-index options, sorted by name.
    robot : Robot, optional
        The robot in SI (``[robot]``): the gait may then be given in SI, ``stiffness`` is
        its r = k l0/(m g), and the store carries SI companions of the outputs.
    si_gait : tuple of (str, float or Axis)
        The gait values given in SI (``speed_mps``, ``height_m``), as given: recorded
        beside ``fixed``/``axes``, which hold them converted (once) to the model's units.

    Examples
    --------
    >>> spec = SweepSpec.create(axes={"knee_angle": [100.0, 120.0]})
    >>> spec.kind, spec.shape, spec.fixed_values["p1"]
    ('linear-knee', (2,), 0.3)
    """

    kind: str
    fixed: tuple[tuple[str, Any], ...]
    axes: tuple[Axis, ...]
    options: tuple[tuple[str, Any], ...]
    robot: Robot | None = None
    si_gait: tuple[tuple[str, Any], ...] = ()

    # ---- construction ----
    @classmethod
    def create(cls, kind: str | None = None, *, fixed: Mapping[str, Any] | None = None,
               axes: Mapping[str, Any] | Sequence[Axis] | None = None, options: Mapping[str, Any] | None = None,
               typed: Mapping[str, str] | None = None, robot: Robot | Mapping[str, Any] | None = None
               ) -> "SweepSpec":
        """A spec from flat setting names.

        Parameters
        ----------
        kind : str, optional
            Leg kind; default the ``leg`` setting's default (``linear-knee``).
        fixed : mapping, optional
            Setting name -> value for the settings that are not swept.
        axes : mapping or sequence of Axis, optional
            Setting name -> range table or list of values.
        options : mapping, optional
            Index options: ``omega_at``, ``omega_units``, ``w_e``, ``w_omega``, ``form``,
            ``require_stable``, ``stability_margin``; and the optional-output requests
            (``stable_window``: see ``segslip.sweep.OPTIONAL_OUTPUTS``).
        typed : mapping, optional
            Setting name -> what the user typed (a TOML key), named in errors.
        robot : Robot or mapping, optional
            The robot, or its settings (``mass``, ``leg_length``, ``leg_stiffness``,
            ``gravity``). With it ``fixed`` and ``axes`` may give ``speed_mps`` [m/s] and
            ``height_m`` [m] instead of ``speed`` and ``height`` (converted once, here),
            and ``stiffness`` follows from it (docs/model.md "Units").

        Returns
        -------
        SweepSpec

        Raises
        ------
        ValueError
            Naming the setting (or ``typed``) and its valid range.

        Examples
        --------
        >>> robot = {"mass": 20.0, "leg_length": 0.5, "leg_stiffness": 7848.0}
        >>> spec = SweepSpec.create(fixed={"speed_mps": 3.5, "height_m": 0.525}, robot=robot)
        >>> round(spec.fixed_values["speed"], 4), spec.fixed_values["height"], spec.fixed_values["stiffness"]
        (1.5803, 1.05, 20.0)
        """
        typed = dict(typed or {})
        kind = _settings.check("leg", _settings.SETTINGS["leg"].default if kind is None else kind,
                                typed=typed.get("leg"))
        robot, fixed, axes, si_gait = _robot_inputs(kind, robot, fixed, axes, typed)
        axis_list = _axes_of(kind, axes, typed)
        resolved = _fixed_settings(kind, dict(fixed or {}), [a.name for a in axis_list], typed)
        index = _index_options(dict(options or {}), typed, robot)
        spec = cls(kind, tuple(sorted((k, _plain(v)) for k, v in resolved.items())), tuple(axis_list),
                   tuple(sorted(index.items())), robot, si_gait)
        spec.validate(typed)
        return spec

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], labels: Mapping[str, str] | None = None) -> "SweepSpec":
        """A spec from the TOML layout (tables leg, gait, ground, options, axes, robot).

        Parameters
        ----------
        data : mapping
            The parsed TOML.
        labels : mapping, optional
            Setting name -> how errors name it, over the TOML keys (e.g. the command-line
            flag that gave the value: ``segslip sweep --mass``).

        Returns
        -------
        SweepSpec
            Errors name the TOML key, e.g. ``[leg] damping_ratio``.

        Examples
        --------
        >>> SweepSpec.from_dict({"leg": {"kind": "straight"}, "axes": {"stiffness": [10, 20]}}).shape
        (2,)
        """
        if not isinstance(data, Mapping):
            raise ValueError(f"a sweep spec must be a table, got {data!r}")
        unknown = sorted(set(data) - set(SECTIONS))
        if unknown:
            raise ValueError(f"unknown section(s) {unknown} (valid: {', '.join(SECTIONS)})")
        for section in SECTIONS:
            if section in data and not isinstance(data[section], Mapping):
                raise ValueError(f"[{section}] must be a table, got {data[section]!r}")
        leg = dict(data.get("leg", {}))
        kind = leg.pop("kind", _settings.SETTINGS["leg"].default)
        if kind not in _settings.LEG_KINDS:
            raise ValueError(f"[leg] kind must be a leg kind, one of {', '.join(map(repr, _settings.LEG_KINDS))}; "
                             f"got {kind!r}")
        fixed, typed = _leg_table(kind, leg)
        for key, value in data.get("gait", {}).items():
            if key not in GAIT_SETTINGS + SI_GAIT_SETTINGS:
                raise ValueError(f"[gait] unknown key {key!r} (valid: {', '.join(GAIT_SETTINGS + SI_GAIT_SETTINGS)})")
            fixed[key], typed[key] = value, f"[gait] {key}"
        for key, value in data.get("ground", {}).items():
            name = key if key.startswith("ground_") else f"ground_{key}"
            if name not in GROUND_SETTINGS:
                raise ValueError(f"[ground] unknown key {key!r} (valid: stiffness_ratio, damping_ratio, storage)")
            if name in fixed:  # both spellings of one setting: neither is silently preferred
                raise ValueError(f"{typed[name]} and [ground] {key} are the same setting: give one of them")
            fixed[name], typed[name] = value, f"[ground] {key}"
        index = dict(data.get("options", {}))
        typed.update({key: f"[options] {key}" for key in index})
        misplaced = sorted(set(index) & set(CONSTRAINT_SETTINGS))
        if misplaced:
            raise ValueError(f"[options] {misplaced[0]} is a constraint: give it in [constraints]")
        for key, value in data.get("constraints", {}).items():
            if key not in CONSTRAINT_SETTINGS:
                raise ValueError(f"[constraints] unknown key {key!r} (valid: {', '.join(CONSTRAINT_SETTINGS)})")
            index[key], typed[key] = value, f"[constraints] {key}"
        axes = dict(data.get("axes", {}))
        typed.update({key: f"[axes] {key}" for key in axes})
        robot = _robot_table(data.get("robot"), typed)
        typed.update(labels or {})
        return cls.create(kind, fixed=fixed, axes=axes, options=index, typed=typed, robot=robot)

    # ---- views ----
    @property
    def fixed_values(self) -> dict[str, Any]:
        """Setting name -> value of every fixed setting."""
        return dict(self.fixed)

    @property
    def option_values(self) -> dict[str, Any]:
        """Index option name -> value."""
        return dict(self.options)

    @property
    def outputs(self) -> tuple[str, ...]:
        """The outputs a sweep of this spec stores: the standard ones and the optional
        ones its options ask for (``segslip.sweep.outputs_for``; part of the spec hash,
        so a store is resumed only with the same outputs).

        Examples
        --------
        >>> SweepSpec.create(options={"stable_window": True}).outputs[-1]
        'stable_window_deg'
        """
        return tuple(outputs_for(self))

    @property
    def axis_names(self) -> tuple[str, ...]:
        """The swept settings, in axis order."""
        return tuple(a.name for a in self.axes)

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape (one entry per axis)."""
        return tuple(len(a.values) for a in self.axes)

    @property
    def size(self) -> int:
        """Number of grid points."""
        return int(np.prod(self.shape, dtype=np.int64)) if self.axes else 1

    def settings(self) -> dict[str, Any]:
        """Every setting of ``segslip.model.options`` this sweep uses, by its name: the
        leg kind under ``leg``, fixed values, the index options, and ``"axis"`` for a
        swept one (recorded as the store's attributes)."""
        out: dict[str, Any] = {"leg": self.kind, **self.fixed_values, **self.option_values}
        out.update({name: "axis" for name in self.axis_names})
        if self.robot is not None:
            out.update(self.robot.settings())
            out.update({name: "axis" if isinstance(value, Axis) else value for name, value in self.si_gait})
        return dict(sorted(out.items()))

    def to_dict(self) -> dict:
        """The canonical form: every value resolved (recorded in stores and summaries)."""
        return {"kind": self.kind, "fixed": dict(self.fixed), "axes": {a.name: a.to_dict() for a in self.axes},
                "options": dict(self.options), "outputs": list(self.outputs),
                "solver": {"scan_points": SCAN_POINTS, "boundary_steps": BOUNDARY_STEPS,
                           "tolerances": DEFAULT_TOLERANCES.to_dict(),
                           **({"stable_window": {**WINDOW_SCAN, "angles": list(WINDOW_SCAN["angles"])}}
                              if "stable_window_deg" in self.outputs else {}),
                           **({"robustness": {**ROBUSTNESS_SCAN, "angles": list(ROBUSTNESS_SCAN["angles"])}}
                              if "max_step_down" in self.outputs else {})},
                **_robot_record(self)}

    def canonical_json(self) -> str:
        """``to_dict`` as compact JSON with sorted keys (computed once per spec: a store's
        creation records and hashes it several times)."""
        cached = self.__dict__.get("_canonical")
        if cached is None:
            cached = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
            object.__setattr__(self, "_canonical", cached)  # a frozen dataclass: not a field, only a cache
        return cached

    def __getstate__(self) -> dict:
        """The fields, without the cached JSON (a spec is sent to every worker)."""
        return {k: v for k, v in self.__dict__.items() if k != "_canonical"}

    def spec_hash(self) -> str:
        """SHA-256 of the canonical spec: a store is resumed only by the same spec."""
        return hashlib.sha256(self.canonical_json().encode()).hexdigest()

    def replace(self, *, fixed: Mapping[str, Any] | None = None, axes: Mapping[str, Any] | None = None,
                options: Mapping[str, Any] | None = None, kind: str | None = None) -> "SweepSpec":
        """A copy with some fixed values, axes or options changed (validated again).

        A name given in ``fixed`` stops being an axis and vice versa; a name the new leg
        kind does not use is dropped.

        Returns
        -------
        SweepSpec
        """
        new_axes = {a.name: a for a in self.axes}
        new_fixed = dict(self.fixed)
        for name, value in (fixed or {}).items():
            new_axes.pop(name, None)
            new_fixed[name] = value
        for name, value in (axes or {}).items():
            new_fixed.pop(name, None)
            new_axes[name] = make_axis(name, value)
        kind = kind or self.kind
        allowed = kind_settings(kind)
        given = set(fixed or {})
        new_fixed = {k: v for k, v in new_fixed.items() if k in allowed and (v is not None or k in given)}
        merged = {**self.option_values, **(options or {})}
        if options and "form" in options and "w_omega" not in options:
            merged["w_omega"] = None  # the form's own default weight (signed -1, literal +1)
        _restore_si_gait(self.si_gait, new_fixed, new_axes, set(fixed or {}) | set(axes or {}))
        return SweepSpec.create(kind, fixed=new_fixed, axes=list(new_axes.values()), options=merged,
                                robot=self.robot)

    # ---- points ----
    def point(self, index: Sequence[int]) -> dict[str, Any]:
        """Every setting at one grid index (flat names)."""
        values = dict(self.fixed)
        for axis, i in zip(self.axes, index):
            values[axis.name] = axis.values[int(i)]
        return values

    def values_of(self, name: str) -> list:
        """The values a setting takes over the grid: its axis's, or its fixed value."""
        for axis in self.axes:
            if axis.name == name:
                return list(axis.values)
        return [self.fixed_values[name]]

    def validate(self, typed: Mapping[str, str] | None = None) -> None:
        """Build the leg and the ground (``segslip.model.build_leg``/``build_ground``) at
        every corner of the grid, so that combinations no single range check sees (a
        leg that cannot work) are refused up front, prefixed with the grid corner."""
        extremes = [sorted({0, len(a.values) - 1, int(np.argmin(a.values)), int(np.argmax(a.values))})
                    for a in self.axes]
        if len(self.axes) <= 10:
            corners: Iterable = itertools.product(*extremes)
        else:
            corners = [tuple(e if j == k else 0 for j in range(len(self.axes)))
                       for k, ext in enumerate(extremes) for e in ext]
        labels = dict(typed or {})
        for index in corners:
            values = {"leg": self.kind, **{k: v for k, v in self.point(index).items() if v is not None}}
            for table, build in (("[leg]", build_leg), ("[ground]", build_ground)):
                try:
                    build(values, typed=labels)
                except ValueError as error:
                    where = ", ".join(f"{a.name}={values[a.name]:g}" for a in self.axes)
                    # a check across settings names no single key: name the TOML table
                    text = str(error) if not labels or str(error).startswith("[") else f"{table} {error}"
                    raise ValueError(text + (f" (at the grid corner {where})" if where else "")) from None
        if self.option_values.get("actuated") or self.option_values.get("cost") == "actuated":
            zetas = self.values_of("ground_damping_ratio")
            if not np.all(np.asarray(zetas, dtype=float) > 0.0):
                named = labels.get("ground_damping_ratio", "ground_damping_ratio")
                raise ValueError(f"{named} must be > 0 with the actuated outputs (the actuated gait's massless "
                                 f"junction needs a ground damper), got {min(zetas):g}")


def _leg_table(kind: str, leg: dict) -> tuple[dict[str, Any], dict[str, str]]:
    """Fixed settings and their TOML keys from the ``[leg]`` table (``kind`` removed)."""
    fixed: dict[str, Any] = {}
    typed: dict[str, str] = {"leg": "[leg] kind"}
    if "attachment" in leg:
        attachment = leg.pop("attachment")
        if isinstance(attachment, (str, bytes)) or not isinstance(attachment, Sequence) or len(attachment) != 2:
            raise ValueError(f"[leg] attachment must be a pair [p1, p2], got {attachment!r}")
        if "p1" in leg or "p2" in leg:
            raise ValueError("[leg] give either attachment = [p1, p2] or p1/p2, not both")
        fixed["p1"], fixed["p2"] = attachment
        typed["p1"], typed["p2"] = "[leg] attachment p1", "[leg] attachment p2"
    valid = options.leg_settings(kind)
    for key, value in leg.items():
        if key not in valid:
            raise ValueError(f"[leg] unknown key {key!r} for a {kind} leg (valid: kind, "
                             f"{'attachment, ' if 'p1' in valid else ''}{', '.join(valid)})")
        fixed[key], typed[key] = value, f"[leg] {key}"
    return fixed, typed


def load_spec(path, *, overrides: Mapping[str, Mapping[str, Any]] | None = None,
              labels: Mapping[str, str] | None = None) -> SweepSpec:
    """A spec from a TOML file.

    Parameters
    ----------
    path : str or path-like
        The TOML file.
    overrides : mapping, optional
        Table name -> keys that replace (or add to) the file's, key by key, e.g.
        ``{"robot": {"mass": 25.0}}`` (the command line's robot and SI gait options).
    labels : mapping, optional
        Setting name -> how errors name an overriding value (its flag).

    Returns
    -------
    SweepSpec

    Raises
    ------
    ValueError
        A missing or unreadable file, bad TOML or a bad spec, naming the file or the key.
    """
    try:
        with open(path, "rb") as handle:
            size = os.fstat(handle.fileno()).st_size
            if size > MAX_SPEC_BYTES:
                raise ValueError(f"spec file {str(path)!r} has {size:,} bytes, above the limit of "
                                 f"{MAX_SPEC_BYTES:,} for a spec (at most {MAX_AXIS_VALUES:,} values per axis): "
                                 "give the axes as ranges {start, stop, num}")
            data = tomllib.load(handle)
    except FileNotFoundError:
        raise ValueError(f"spec file {str(path)!r} does not exist") from None
    except IsADirectoryError:
        raise ValueError(f"spec file {str(path)!r} is a directory, not a TOML file") from None
    except OSError as error:
        raise ValueError(f"cannot read the spec file {str(path)!r}: {error.strerror or error}") from None
    except UnicodeDecodeError as error:
        raise ValueError(f"spec file {str(path)!r} is not valid TOML: {error}") from None
    except tomllib.TOMLDecodeError as error:
        raise ValueError(f"spec file {str(path)!r} is not valid TOML: {error}") from None
    own = {table: dict(values) for table, values in data.items() if isinstance(values, Mapping)}
    for table, values in (overrides or {}).items():
        current = data.get(table, {})
        if values and isinstance(current, Mapping):  # a table that is not one: from_dict refuses it
            data[table] = {**current, **values}
    spec = SweepSpec.from_dict(data, labels)
    _warn_stale_si_gait(own, data, overrides or {}, labels or {})
    return spec


class StaleSIWarning(UserWarning):
    """A spec's gait value in SI kept under a robot given over the spec's: the same metres
    or m/s are another height or speed for the new robot."""


def _robot_scales(table: Mapping[str, Any]) -> dict[str, float]:
    """The robot's units of length and speed (l0 and sqrt(g l0))."""
    length = float(table["leg_length"])
    gravity = float(table.get("gravity", options.SETTINGS["gravity"].default))
    return {"length": length, "speed": math.sqrt(gravity * length)}


def _warn_stale_si_gait(own: Mapping[str, Mapping], data: Mapping[str, Mapping], overrides: Mapping[str, Mapping],
                        labels: Mapping[str, str]) -> None:
    """Warn, naming the key and the value used, for each of the spec's own ``speed_mps``
    and ``height_m`` values that the overriding robot makes another speed or height
    (its leg length or gravity changed). The merged robot has been validated; the
    spec's own table may lack what the command line supplies."""
    before, after = own.get("robot"), data.get("robot")
    if not overrides.get("robot") or not isinstance(before, Mapping) or not isinstance(after, Mapping):
        return
    if "leg_length" not in before:  # the spec's SI values had no length unit of their own to go stale
        return
    old, new = _robot_scales(before), _robot_scales(after)
    for si_name, (name, quantity) in options.SI_GAIT.items():
        value = own.get("gait", {}).get(si_name)
        if value is None or si_name in overrides.get("gait", {}) or old[quantity] == new[quantity]:
            continue
        unit = "leg lengths" if quantity == "length" else "sqrt(g l0)"
        warnings.warn(f"[gait] {si_name} = {value:g} {options.SETTINGS[si_name].unit} is the spec's, kept for the "
                      f"robot given over it: {name} {value / new[quantity]:.4g} {unit} instead of the spec's "
                      f"{value / old[quantity]:.4g}; set it with {labels.get(si_name, '[gait] ' + si_name)} "
                      f"(--{si_name.replace('_', '-')} on the command line)",
                      StaleSIWarning, stacklevel=3)


# --------------------------------------------------------------------------- the robot
def _robot_table(table: Mapping[str, Any] | None, typed: dict) -> dict | None:
    """The ``[robot]`` table's settings (their TOML keys added to ``typed``), or None."""
    if table is None:
        return None
    unknown = sorted(set(table) - set(options.ROBOT_SETTINGS))
    if unknown:
        raise ValueError(f"[robot] unknown key(s) {unknown} (valid: {', '.join(options.ROBOT_SETTINGS)})")
    typed.update({key: f"[robot] {key}" for key in table})
    return dict(table)


_ROBOT_NEEDS = "a robot ([robot] mass, leg_length, leg_stiffness; robot= in Python)"


def _robot_inputs(kind: str, robot, fixed: Mapping[str, Any] | None, axes, typed: Mapping[str, str]):
    """(robot, fixed, axes, si_gait): the robot built, the gait given in SI converted to
    the model's units once (fixed values by ``segslip.model.units.model_values``, axes
    value by value with the same division), ``stiffness`` set to the robot's r, and the
    SI inputs as given (docs/model.md "Units")."""
    if robot is not None and not isinstance(robot, Robot):
        if not isinstance(robot, Mapping):
            raise ValueError(f"robot must be a segslip.Robot or a mapping of {', '.join(options.ROBOT_SETTINGS)}, "
                             f"got {robot!r}")
        robot = robot_from_settings(robot, typed, needs="[robot] mass, leg_length and leg_stiffness")
    fixed = check.mapping("fixed", fixed)
    items = _axis_items(axes)
    axis_names = {name for name, _ in items}
    misplaced = [name for name in options.ROBOT_SETTINGS if name in fixed or name in axis_names]
    if misplaced:
        name = misplaced[0]
        raise ValueError(f"{typed.get(name, name)} is a setting of the robot: give it in [robot] (robot= in Python)")
    si_gait: dict[str, Any] = {}
    for si_name, (name, _) in options.SI_GAIT.items():
        given = [key for key in (name, si_name) if key in fixed or key in axis_names]
        if len(given) == 2 or (si_name in fixed and si_name in axis_names):
            raise ValueError(f"give either {typed.get(name, name)} or {typed.get(si_name, si_name)}, not both "
                             f"({si_name} is {name} in SI)")
        if si_name in fixed:
            si_gait[si_name] = options.check(si_name, fixed[si_name], typed.get(si_name))
    if robot is not None and "stiffness" in axis_names:
        raise ValueError(f"{typed.get('stiffness', 'axis stiffness')} cannot be swept with a robot: r = k l0/(m g) "
                         "follows from its leg_stiffness (one spec per robot, or no robot)")
    converted = model_values({**fixed, "leg": kind}, robot, typed, needs=_ROBOT_NEEDS)
    converted.pop("leg")
    new_items = []
    for name, definition in items:
        if name in options.SI_GAIT:
            label = typed.get(name, f"axis {name}")
            if robot is None:
                raise ValueError(f"{label} is in {options.SETTINGS[name].unit} and needs {_ROBOT_NEEDS}")
            axis = make_axis(name, definition, label)
            model_name, quantity = options.SI_GAIT[name]
            si_gait[name] = axis
            values = robot.from_si(np.asarray(axis.values, dtype=float), quantity)
            name, definition = model_name, Axis(model_name, tuple(float(v) for v in values), axis.scale)
        new_items.append((name, definition))
    return robot, converted, dict(new_items), tuple(sorted(si_gait.items()))


def _robot_record(spec: SweepSpec) -> dict:
    """The robot and the SI gait inputs in the canonical spec (absent without a robot, so
    that a spec without one keeps its hash)."""
    if spec.robot is None:
        return {}
    return {"robot": spec.robot.settings(),
            "si_gait": {name: value.to_dict() if isinstance(value, Axis) else value for name, value in spec.si_gait}}


def _restore_si_gait(si_gait, new_fixed: dict, new_axes: dict, changed: set) -> None:
    """In ``replace``: a gait value given in SI and not changed is passed on as given (in
    SI), so the new spec converts and records it as the old one did."""
    for si_name, value in si_gait:
        name = options.SI_GAIT[si_name][0]
        if name in changed:
            continue
        if isinstance(value, Axis) and name in new_axes:
            new_axes[name] = value
        elif not isinstance(value, Axis) and name in new_fixed:
            del new_fixed[name]
            new_fixed[si_name] = value
