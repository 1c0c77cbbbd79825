"""Every modelling choice and parameter, declared once: its name, default, unit and
valid range (docs/model.md gives the reasons for each default).

The ``name`` of a setting is the Python keyword, the TOML key of a sweep spec and the
store attribute; its ``flag`` is the command-line option (old spellings stay as
``aliases``). The API, the CLI, the TOML spec and the store all read these records, so
a default or a range is changed here and nowhere else.

This module is plain Python (no numpy, no numba): the command line imports it to print
``--help`` quickly.

Examples
--------
>>> from segslip.model import options
>>> options.SETTINGS["p1"].default
0.3
>>> options.check("damping_ratio", 0.2)
0.2
>>> options.check("damping_ratio", -0.1, typed="--zeta")
Traceback (most recent call last):
    ...
ValueError: --zeta must be >= 0, got -0.1 (valid range: [0, inf))
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Any, Mapping

LEG_KINDS = ("straight", "linear-knee", "rotational-knee")
NORMALIZATIONS = ("touchdown", "knee")
DAMPING_RULES = ("reflected", "knee", "direct")
GROUND_STORAGE = ("lost", "returned")
OMEGA_AT = ("stance_min", "touchdown", "stance_mean")
OMEGA_UNITS = ("reach", "leg_length")
PI_FORMS = ("signed", "literal")
ROOTS = ("smallest", "stable", "closest")
#: what the performance index ranks as the cost: e* of the passive gait, or what the
#: actuated gait's motors pay (actuated_cost)
COSTS = ("passive", "actuated")
#: the actuators of the actuated gait (docs/model.md "Actuated gait"; segslip.cost.ACTUATORS)
ACTUATORS = ("hip_torque", "leg_thrust", "rest_length")

#: ``outputs``: optional sweep outputs (TOML ``[options]`` of a sweep spec, like ``index``)
#: ``actuator``: the actuated gait's settings (also in ``[options]``)
#: ``constraints``: limits a design must meet to be ranked (TOML ``[constraints]``)
#: ``simulator``: settings of the exported simulator model only (``segslip.export``)
GROUPS = ("leg", "gait", "ground", "index", "outputs", "actuator", "constraints", "robot", "simulator")


@dataclass(frozen=True)
class Setting:
    """One named parameter or modelling choice.

    Parameters
    ----------
    name : str
        Python keyword, TOML key and store attribute.
    default : object
        The default on every surface; None means "not given" (solved for, or unused).
    group : str
        ``leg``, ``gait``, ``ground``, ``index``, ``outputs`` or ``robot`` (the TOML
        table it belongs to; the index settings are the ``[options]`` table).
    help : str
        One line for ``--help`` and the docs.
    unit : str
        Unit of the dimensionless value (``""`` for pure numbers).
    kind : str
        ``real``, ``choice`` or ``bool``.
    low, high : float
        Valid range of a real setting.
    low_open, high_open : bool
        Whether each end of the range is excluded.
    choices : tuple of str
        Valid values of a choice setting.
    legs : tuple of str
        Leg kinds the setting applies to (all of them by default).
    aliases : tuple of str
        Older command-line spellings still accepted.
    integer : bool
        A real setting that must be a whole number (a count): checked as one and
        returned as an ``int``.
    """

    name: str
    default: Any
    group: str
    help: str
    unit: str = ""
    kind: str = "real"
    low: float = -math.inf
    high: float = math.inf
    low_open: bool = True
    high_open: bool = True
    choices: tuple[str, ...] = ()
    legs: tuple[str, ...] = LEG_KINDS
    aliases: tuple[str, ...] = field(default=())
    integer: bool = False

    @property
    def flag(self) -> str:
        """The command-line option: ``--`` and the name with dashes."""
        return "--" + self.name.replace("_", "-")

    @property
    def range_text(self) -> str:
        """The valid range as text, e.g. ``(0, 180)`` or ``one of 'lost', 'returned'``."""
        if self.kind == "choice":
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "bool":
            return "true or false"
        low = "-inf" if self.low == -math.inf else f"{self.low:g}"
        high = "inf" if self.high == math.inf else f"{self.high:g}"
        return f"{'(' if self.low_open else '['}{low}, {high}{')' if self.high_open else ']'}"

    def check(self, value: Any, typed: str | None = None) -> Any:
        """The value, validated and normalised (a float, a choice string or a bool).

        Parameters
        ----------
        value : object
            What the user gave.
        typed : str, optional
            What the user typed to give it (a CLI flag, a TOML key); the error names it.
            Defaults to the setting's name.

        Returns
        -------
        float or str or bool
            The value in its canonical type.

        Raises
        ------
        ValueError
            Naming ``typed``, the value and the valid range.
        """
        label = typed or self.name
        if self.kind == "choice":
            text = getattr(value, "value", value)  # an Enum member from the command line
            if text not in self.choices:
                raise ValueError(f"{label} must be {self.range_text}; got {value!r}")
            return str(text)
        if self.kind == "bool":
            if _is_boolean(value):
                return bool(value)
            raise ValueError(f"{label} must be true or false, got {value!r}")
        number = real_number(label, value)
        above = number > self.low if self.low_open else number >= self.low
        below = number < self.high if self.high_open else number <= self.high
        if not (above and below):
            if self.high == math.inf and self.low == 0.0:
                relation = "> 0" if self.low_open else ">= 0"
                raise ValueError(f"{label} must be {relation}, got {value!r} (valid range: {self.range_text})")
            raise ValueError(f"{label} must be in {self.range_text}, got {value!r}")
        if self.integer:
            if not float(number).is_integer():
                raise ValueError(f"{label} must be a whole number in {self.range_text}, got {value!r}")
            return int(number)
        return number


def _is_boolean(value: Any) -> bool:
    """Python's bool or numpy's (``numpy.bool``, named ``bool_`` before numpy 2),
    without importing numpy."""
    return isinstance(value, bool) or (type(value).__module__ == "numpy" and type(value).__name__ in ("bool", "bool_"))


def real_number(label: str, value: Any) -> float:
    """A finite real number, or a ValueError naming ``label``.

    Booleans (Python's and numpy's) are refused: ``True`` is not a stiffness. A numpy
    scalar or 0-d array counts as its number; a longer array is refused by name.
    """
    if type(value) is float:  # the common case (every point of a sweep): nothing to convert
        number = value
    else:
        number = _converted(label, value)
    if not math.isfinite(number):
        raise ValueError(f"{label} must be finite, got {value!r}")
    return number


def _converted(label: str, value: Any) -> float:
    """``value`` as a float, refused by name when it is not one real number (see
    ``real_number``)."""
    if _is_boolean(value):
        raise ValueError(f"{label} must be a real number, got {value!r}")
    shape = getattr(value, "shape", None)
    if shape not in (None, ()):
        raise ValueError(f"{label} must be a single real number, got an array of shape {tuple(shape)}")
    if isinstance(value, str) or not hasattr(value, "__float__"):
        raise ValueError(f"{label} must be a real number, got {value!r}")
    try:
        return float(value)
    except OverflowError:  # an int beyond float's range (10**400): not finite either
        raise ValueError(f"{label} must be finite, got an integer of {len(str(abs(int(value))))} digits") from None


_KNEE = ("linear-knee", "rotational-knee")
#: the range of the relative leg stiffness r (why: beside its Setting)
STIFFNESS_MIN, STIFFNESS_MAX = 1e-2, 1e12
#: the straightest rest knee of a rotational knee spring: its lever l1 l2 sin(phi0) and the
#: knee angle from the law of cosines lose digits as 1/(180 - phi0)^2 (the touchdown
#: stiffness is off by 1e-10 relative at 179.9 deg, 3e-8 at 179.99 and 1% at 179.99999)
ROTATIONAL_KNEE_ANGLE_MAX = 179.9
#: the stiffest ground computed (why: beside its Setting); rigid to double precision there
GROUND_STIFFNESS_RATIO_MAX = 1e20
#: nearest attachment of the knee spring to the knee, as a fraction of the segment
P_MIN = 1e-3

SETTINGS: dict[str, Setting] = {s.name: s for s in (
    # ---- the leg (docs/model.md "Legs", "Dampers")
    Setting("leg", "linear-knee", "leg", "Leg model: the paper's knee leg with a linear spring by default.",
            kind="choice", choices=LEG_KINDS),
    # r below STIFFNESS_MIN: the leg compresses 100 leg lengths under the body's weight (static
    # compression l0 / r), so no stride lands without the hip on the ground, and the default ground
    # (rg = 100 r) would sink more than a leg length. r above STIFFNESS_MAX: the stance lasts ~pi /
    # sqrt(r) and the leg compresses ~1/sqrt(r); the integrator resolves that in 17-19 steps up to
    # r = 1e14, needs 8,185 at 1e15 and underflows its minimum step (1e-14) at 1e18, so the bound
    # keeps two decades of margin, where e* is within 1e-5 of its rigid-leg limit.
    Setting("stiffness", 20.0, "leg", "Relative stiffness r = k l0/(m g) at touchdown (the knee spring's own "
            "constant with normalization=knee).", low=STIFFNESS_MIN, high=STIFFNESS_MAX, low_open=False,
            high_open=False),
    Setting("segment_ratio", 1.0, "leg", "Segment ratio lambda = thigh/shank.", low=0.0, legs=_KNEE,
            aliases=("--ratio",)),
    Setting("knee_angle", 110.0, "leg", "Rest internal knee angle phi0 (at most "
            f"{ROTATIONAL_KNEE_ANGLE_MAX:g} on a rotational-knee leg).", unit="deg", low=0.0, high=180.0,
            legs=_KNEE),
    # an end anchored nearer the knee than P_MIN of its segment gives the spring no lever
    Setting("p1", 0.3, "leg", "Spring attachment on the thigh, fraction of l1 from the knee.", low=P_MIN,
            high=1.0, low_open=False, high_open=False, legs=("linear-knee",)),
    Setting("p2", 0.6, "leg", "Spring attachment on the shank, fraction of l2 from the knee.", low=P_MIN,
            high=1.0, low_open=False, high_open=False, legs=("linear-knee",)),
    Setting("damping_ratio", 0.1, "leg", "Leg damping ratio zeta (the damper is sized by the damping rule).",
            low=0.0, low_open=False, aliases=("--zeta",)),
    Setting("normalization", "touchdown", "leg", "What is held equal across designs: the touchdown stiffness, "
            "or the knee spring constant (docs/model.md).", kind="choice", choices=NORMALIZATIONS, legs=_KNEE),
    Setting("damping", "reflected", "leg", "How the damper is sized from the damping ratio (docs/model.md).",
            kind="choice", choices=DAMPING_RULES),
    Setting("damper", None, "leg", "Damper on the spring's own coordinate (damping=direct only).", low=0.0,
            low_open=False),
    # ---- the gait (docs/model.md "Return map and fixed points")
    Setting("speed", 1.6, "gait", "Apex forward speed.", unit="sqrt(g l0)", low=0.0, low_open=False),
    Setting("height", 1.05, "gait", "Apex height of the hip.", unit="l0", low=0.0),
    Setting("touchdown_angle", None, "gait", "Touchdown angle of the leg from the vertical (solved when not "
            "given).", unit="deg", low=0.0, high=90.0, low_open=False, aliases=("--angle",)),
    Setting("energy", None, "gait", "Energy per unit weight E = speed^2/2 + height.", unit="l0", low=0.0),
    Setting("root", "smallest", "gait", "Which fixed point a request with several returns: the smallest "
            "touchdown angle (then the lowest apex, then the slowest), the first self-stable one, or the one "
            "closest to root_near.", kind="choice", choices=ROOTS),
    Setting("root_near", None, "gait", "The touchdown angle root=closest picks the fixed point nearest to.",
            unit="deg", low=0.0, high=90.0, low_open=False),
    # the gait in SI (a robot needed): converted to speed and height once, on input
    Setting("speed_mps", None, "gait", "Apex forward speed in SI (needs the robot; converted to speed).",
            unit="m/s", low=0.0, low_open=False),
    Setting("height_m", None, "gait", "Apex height of the hip in SI (needs the robot; converted to height).",
            unit="m", low=0.0),
    # ---- the ground (docs/model.md "Ground")
    # the ground loss follows its rigid-ground law (proportional to ratio^-3/2) to 1e-9 relative
    # up to 1e20, where the ground's deflection under the peak force (~1e-20 l0) is below the
    # double-precision resolution of the leg length and its time constant 2 zeta_g / sqrt(rg)
    # (~1e-11) approaches the integrator's minimum step (1e-14): the ground is rigid to double
    # precision, so a larger ratio changes no result. Beyond ~1e24 the energy stored at liftoff
    # stops falling (a rounding floor) and beyond ~1e152 rg^2 overflows.
    Setting("ground_stiffness_ratio", 100.0, "ground", "Ground stiffness rg / r.", low=0.0,
            high=GROUND_STIFFNESS_RATIO_MAX, high_open=False),
    Setting("ground_damping_ratio", 0.5, "ground", "Ground damping ratio zeta_g.", low=0.0, low_open=False,
            aliases=("--ground-zeta",)),
    Setting("ground_storage", "lost", "ground", "Energy left in the ground spring at liftoff: lost or returned.",
            kind="choice", choices=GROUND_STORAGE),
    # ---- the performance index (docs/model.md "Mobility and performance index")
    Setting("omega_at", "stance_min", "index", "Where mobility is measured: at the deepest compression, at "
            "touchdown or averaged over stance.", kind="choice", choices=OMEGA_AT),
    Setting("omega_units", "reach", "index", "Mobility per squared half reach, or in leg lengths.",
            kind="choice", choices=OMEGA_UNITS),
    Setting("w_e", 1.0, "index", "Weight of e* in the performance index."),
    Setting("w_omega", None, "index", "Weight of mobility in the performance index (default -1 signed, "
            "+1 literal)."),
    Setting("form", "signed", "index", "Performance index form: signed weights, or the paper's literal sum.",
            kind="choice", choices=PI_FORMS),
    # ---- stability in design (docs/model.md "Stability in design")
    Setting("require_stable", False, "index", "Rank only self-stable designs: the index, the best cell and the "
            "optimiser skip a design whose |eigenvalue| is not below 1 - stability_margin.", kind="bool"),
    Setting("cost", "passive", "index", "The cost the index ranks: e* of the passive gait (the paper's), or "
            "actuated_cost, the positive work per distance of the actuated gait under the actuator settings "
            "(its outputs are then stored too).", kind="choice", choices=COSTS),
    Setting("stability_margin", 0.0, "index", "Margin of require_stable: a design counts when |eigenvalue| <= "
            "1 - margin (|eigenvalue| < 1 at margin 0).", low=0.0, high=1.0, low_open=False),
    # ---- constraints in design (docs/model.md "Constraints in design"): limits, not weights
    # in eq. 19, so the index keeps its meaning and a designer's limit is a limit. Each is
    # given dimensionless or in SI (the _nm, _n, _w, _m twin: needs the robot), not both; a
    # design beyond one is excluded as an unstable one is under require_stable
    # (segslip.sweep.CONSTRAINTS says which output each limits and which option adds it)
    Setting("max_knee_torque", None, "constraints", "Admit only designs whose peak knee torque over the stance "
            "(from the internal loads) is at most this.", unit="m g l0", low=0.0),
    Setting("max_knee_torque_nm", None, "constraints", "max_knee_torque in N m (needs the robot).", unit="N m",
            low=0.0),
    Setting("max_leg_force", None, "constraints", "Admit only designs whose peak leg force over the stance is at "
            "most this.", unit="m g", low=0.0),
    Setting("max_leg_force_n", None, "constraints", "max_leg_force in N (needs the robot).", unit="N", low=0.0),
    Setting("max_mean_power", None, "constraints", "Admit only designs whose mean power lost (leg and ground "
            "losses per stride over the stride time: what an actuator must supply on average) is at most this.",
            unit="m g sqrt(g l0)", low=0.0),
    Setting("max_mean_power_w", None, "constraints", "max_mean_power in W (needs the robot).", unit="W", low=0.0),
    Setting("min_step_down", None, "constraints", "Admit only designs whose gait survives a step down of at least "
            "this for 50 strides, open loop (max_step_down >= min_step_down).", unit="l0", low=0.0, high=5.0,
            low_open=False, high_open=False),
    Setting("min_step_down_m", None, "constraints", "min_step_down in metres (needs the robot).", unit="m",
            low=0.0, low_open=False),
    Setting("min_viability_measure", None, "constraints", "Admit only designs whose viability measure (the share "
            "of touchdown angles keeping the gait's apex viable) is at least this.", low=0.0, high=1.0,
            low_open=False, high_open=False),
    Setting("max_actuated_cost", None, "constraints", "Admit only designs whose actuated cost (the actuator's "
            "positive work per distance, under the actuator settings) is at most this.", low=0.0),
    Setting("max_actuator_power", None, "constraints", "Admit only designs whose actuated gait's peak actuator "
            "power is at most this.", unit="m g sqrt(g l0)", low=0.0),
    Setting("max_actuator_power_w", None, "constraints", "max_actuator_power in W (needs the robot).", unit="W",
            low=0.0),
    # ---- optional sweep outputs (segslip.sweep.OPTIONAL_OUTPUTS says which setting adds which output)
    Setting("stable_window", False, "outputs", "Also store stable_window_deg, the width of the self-stable "
            "touchdown-angle window at the gait's energy (a scan of touchdown angles per design).", kind="bool"),
    Setting("actuated", False, "outputs", "Also store the actuated gait of every design under the actuator "
            "settings (docs/model.md \"Actuated gait\"): actuated_status, actuated_cost, actuated_cost_regen, "
            "actuator_magnitude, actuator_peak, actuator_peak_power, actuated_spectral_radius, actuated_stable.",
            kind="bool"),
    Setting("internal_loads", False, "outputs", "Also store peak_knee_torque, peak_thigh_axial and "
            "peak_shank_axial, the peak internal loads over the stance (docs/model.md \"Internal forces\").",
            kind="bool"),
    # ---- the actuated gait (docs/model.md "Actuated gait"): what the motors pay
    Setting("actuator", "hip_torque", "actuator", "Actuator of the actuated gait: a constant hip torque in stance "
            "(the paper's eq. 1), a thrust scaling the leg force in decompression, or a series actuator "
            "lengthening the spring's rest length in decompression.", kind="choice", choices=ACTUATORS),
    Setting("regeneration_efficiency", 0.0, "actuator", "Share eta of the actuator's negative work the motor "
            "recovers: actuated_cost_regen = (positive work - eta negative work) / stride length.",
            low=0.0, high=1.0, low_open=False, high_open=False),
    Setting("thrust_time", 0.1, "actuator", "Time over which the rest_length actuator extends, from the deepest "
            "compression (a half-cosine ramp).", unit="sqrt(l0/g)", low=0.0),
    # the robustness outputs run one viability kernel per design: at segslip.viability's
    # 180 x 161 grid that is ~0.2 s a design, so the tutorial's 1116-design plane would take
    # minutes; 60 x 81 (1 deg apart) moves the measure by about 0.01 (benchmarks/bench_sweep_robustness.py)
    Setting("robustness", False, "outputs", "Also store max_step_down, max_step_up, viability_measure and "
            "viable_fraction: each design's step tolerance and viability (docs/model.md \"Robustness in design\").",
            kind="bool"),
    Setting("robustness_heights", 60, "outputs", "Apex heights of the viability grid of the robustness outputs "
            "(segslip.viability's default: 180).", low=2, high=1000, low_open=False, high_open=False, integer=True),
    Setting("robustness_angles", 81, "outputs", "Touchdown angles of the viability grid of the robustness outputs, "
            "over -10 to 70 deg (segslip.viability's default: 161).", low=2, high=1000, low_open=False,
            high_open=False, integer=True),
    # ---- counting every gait of a request (docs/model.md "The first gait"): the first-gait
    # search stops once the smallest root is proven; the count needs the scan to its end
    Setting("count_solutions", False, "outputs", "Count every fixed point of each request (n_solutions; a sweep "
            "stores it): the search then scans past the first gait to the end of its grid. Without it n_solutions "
            "is absent.", kind="bool", aliases=("--all",)),
    # ---- the robot in SI (docs/model.md "Units"): optional; with it the gait may be given
    # in SI and results carry SI companions. r = leg_stiffness * leg_length / (mass * gravity).
    Setting("mass", None, "robot", "Robot body mass (with leg_length and leg_stiffness: the robot).",
            unit="kg", low=0.0),
    Setting("leg_length", None, "robot", "Robot free leg length l0 (hip to foot at rest).", unit="m", low=0.0),
    Setting("leg_stiffness", None, "robot", "Robot leg stiffness at touchdown k (the knee spring's own "
            "constant with normalization=knee); gives r = k l0/(m g).", unit="N/m", low=0.0),
    Setting("gravity", 9.81, "robot", "Gravitational acceleration g of the robot's world.", unit="m/s^2",
            low=0.0),
    # ---- the exported simulator model (docs/simulator.md): segslip's leg is massless, a
    # simulator's segments need mass. 1e-4: on stiff contact (ground_stiffness_ratio 1e6)
    # MuJoCo's gait then stays within 0.8 % of segslip's fixed point over 10 strides, and
    # 1e-3 drifts by 2-3 % (docs/validation.md); lighter costs nothing more there (the
    # contact, not the segments, sets the time step) but gains little. Above 0.5 a segment
    # would outweigh half the body.
    Setting("segment_mass_ratio", 1e-4, "simulator", "Mass of each leg segment over the body's, in the exported "
            "simulator model (segslip's own leg is massless).", low=0.0, high=0.5, high_open=False),
)}

#: the default gait: apex speed and height (the study's; the paper states none)
DEFAULT_GAIT = {"speed": SETTINGS["speed"].default, "height": SETTINGS["height"].default}
#: the settings of a robot in SI (``segslip.model.Robot``)
ROBOT_SETTINGS = ("mass", "leg_length", "leg_stiffness", "gravity")
#: gait settings given in SI -> (the dimensionless setting, the quantity of ``Robot.unit``)
SI_GAIT = {"speed_mps": ("speed", "speed"), "height_m": ("height", "length")}
#: the default spring placement of a linear knee leg (p1 != p2: at p1 = p2 the leg is a straight spring)
DEFAULT_ATTACHMENT = (SETTINGS["p1"].default, SETTINGS["p2"].default)


def check(name: str, value: Any, typed: str | None = None) -> Any:
    """Validate ``value`` for the setting ``name`` (see ``Setting.check``).

    Examples
    --------
    >>> check("knee_angle", 200.0, typed="[axes] knee_angle")
    Traceback (most recent call last):
        ...
    ValueError: [axes] knee_angle must be in (0, 180), got 200.0
    """
    return SETTINGS[name].check(value, typed)


def defaults(group: str | None = None) -> dict[str, Any]:
    """Every setting's default, or those of one group (``leg``, ``gait``, ``ground``,
    ``index``, ``robot``)."""
    return {s.name: s.default for s in SETTINGS.values() if group is None or s.group == group}


@functools.cache  # found once per kind: every leg a sweep builds asks
def leg_settings(kind: str) -> tuple[str, ...]:
    """Names of the leg settings a leg of ``kind`` uses (besides ``leg`` itself)."""
    return tuple(s.name for s in SETTINGS.values() if s.group == "leg" and s.name != "leg" and kind in s.legs)


def resolve(values: Mapping[str, Any], typed: Mapping[str, str] | None = None) -> dict[str, Any]:
    """Every leg, gait and ground setting with ``values`` filled in over the defaults,
    each validated; unknown names are refused.

    Parameters
    ----------
    values : mapping
        Setting name -> value (the flat names of ``SETTINGS``).
    typed : mapping, optional
        Setting name -> what the user typed for it (a flag, a TOML key), for errors.

    Returns
    -------
    dict
        Name -> canonical value, defaults included (``None`` stays ``None``).
    """
    typed = dict(typed or {})
    unknown = sorted(set(values) - set(SETTINGS))
    if unknown:
        raise ValueError(f"unknown setting(s) {unknown} (valid: {', '.join(SETTINGS)})")
    # the defaults in canonical form, in SETTINGS order; a given value replaces its slot
    out = dict(_checked_defaults())
    for name, value in values.items():
        out[name] = None if value is None else SETTINGS[name].check(value, typed.get(name))
    return out


@functools.cache
def _checked_defaults() -> dict[str, Any]:
    """Every setting's default as ``Setting.check`` returns it, checked on the first call
    only: ``resolve`` runs once per design point in a sweep or an optimisation, and the
    defaults' checks were most of its time. (Shared: ``resolve`` copies it.)"""
    return {name: None if setting.default is None else setting.check(setting.default)
            for name, setting in SETTINGS.items()}
