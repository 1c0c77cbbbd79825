"""One design of the plane: the controls that describe it, its gait, its numbers, its
SI values for a robot, and its downloads (a TOML spec fragment, JSON).

No Panel here: the page (``_app``) calls these functions, and the tests call them
without a browser. The gait is ``segslip.fixed_point`` (docs/model.md "Return map and
fixed points") and the stride drawn is ``segslip.stride`` from that fixed point with its
trajectory; costs are ``segslip.cost`` (eqs. 13-18), PI is eq. 19 against the plane's
own min(e*) and max(omega).
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from typing import Any

from ..model import LEGS, Ground, Robot, build_leg, leg_class
from ..model import options
from ..model import validate as check

#: map quantities: key -> (dataset variable or derived name, label, optimum: "min" | "max" | None)
MAP_QUANTITIES: dict[str, tuple[str, str, str | None]] = {
    "e*": ("cost_of_locomotion", "cost of locomotion e* [dimensionless]", "min"),
    "mobility": ("mobility", "mobility omega [dimensionless]", "max"),
    "PI": ("performance_index", "performance index PI [dimensionless, least is best]", "min"),
    "eigenvalue": ("eigenvalue", "eigenvalue of the return map [dimensionless]", None),
    "stable": ("stable", "self-stable (|eigenvalue| < 1)", None),
}
#: the yes/no quantities (dataset variables): mapped in two colours, no optimum
BOOLEAN_QUANTITIES = {"stable"}
#: optional outputs where more is better (the rest are loads: less is better): the stable
#: window and the robustness outputs (a larger step survived, a larger viable share)
_MAXIMISED_OUTPUTS = ("stable_window_deg", "max_step_down", "max_step_up", "viability_measure", "viable_fraction")


def _optional_quantities() -> dict[str, tuple[str, str, str | None]]:
    """A map quantity per optional sweep output a store may hold (``sweep._outputs``, so
    the names cannot drift from what stores write), except the SI companions: the map is
    dimensionless like its axes. Key: the output's name in words, without its unit."""
    from ..sweep import OPTIONAL_OUTPUTS, SI_OUTPUTS

    out = {}
    for name, declared in OPTIONAL_OUTPUTS.items():
        # status codes are no map (a grey cell gives its reason); yes/no outputs are, in two colours
        if name in SI_OUTPUTS or not (declared.dtype.startswith("float") or declared.dtype == "bool"):
            continue
        if declared.dtype == "bool":
            BOOLEAN_QUANTITIES.add(name)
        key = name.removesuffix("_deg").replace("_", " ")
        label = f"{declared.long_name} [{declared.units}]" if declared.units else declared.long_name
        sense = None if declared.dtype == "bool" else "max" if name in _MAXIMISED_OUTPUTS else "min"
        out[key] = (name, label, sense)
    return out


MAP_QUANTITIES.update(_optional_quantities())
#: the leg kinds with a knee: the plane is segment_ratio x knee_angle
PLANE_KINDS = tuple(kind for kind, cls in LEGS.items() if cls.segmented)
#: the controls checked by their setting's declaration, in the order of the page
VALIDATED = ("stiffness", "speed", "height", "damping_ratio", "p1", "p2", "normalization", "damping",
             "ground_stiffness_ratio", "ground_damping_ratio", "ground_storage", "omega_at", "omega_units")


def _default(name: str) -> Any:
    """The library's one default of a setting (``segslip.model.options``)."""
    return options.SETTINGS[name].default


@dataclass(frozen=True)
class DesignControls:
    """What the page's controls say (the sweep spec's flat names, docs/model.md); every
    default is the library's own (``segslip.model.options``).

    Parameters
    ----------
    kind : str
        ``linear-knee`` or ``rotational-knee`` (the plane needs a knee).
    stiffness : float
        Relative stiffness r = k l0 / (m g).
    speed, height : float
        Apex speed [sqrt(g l0)] and apex height [l0] of the gait.
    damping_ratio : float
        Leg damping ratio zeta.
    p1, p2 : float
        Spring attachment fractions of the linear knee.
    normalization, damping : str
        Modelling options of the knee leg (docs/model.md "Legs").
    ground_stiffness_ratio, ground_damping_ratio, ground_storage
        The ground (docs/model.md "Losses").
    omega_at, omega_units : str
        Mobility options (eq. 18).
    robot_mass, robot_leg_length : float
        The robot the SI values are for [kg], [m]; its leg stiffness follows from r.
    robot_gravity : float
        The robot's gravitational acceleration [m/s^2] (a store's ``[robot] gravity``).

    Examples
    --------
    >>> controls = DesignControls()
    >>> controls.leg(1.0, 110.0).kind
    'linear-knee'
    """

    kind: str = field(default_factory=lambda: _default("leg"))
    stiffness: float = field(default_factory=lambda: _default("stiffness"))
    speed: float = field(default_factory=lambda: _default("speed"))
    height: float = field(default_factory=lambda: _default("height"))
    damping_ratio: float = field(default_factory=lambda: _default("damping_ratio"))
    p1: float = field(default_factory=lambda: _default("p1"))
    p2: float = field(default_factory=lambda: _default("p2"))
    normalization: str = field(default_factory=lambda: _default("normalization"))
    damping: str = field(default_factory=lambda: _default("damping"))
    ground_stiffness_ratio: float = field(default_factory=lambda: _default("ground_stiffness_ratio"))
    ground_damping_ratio: float = field(default_factory=lambda: _default("ground_damping_ratio"))
    ground_storage: str = field(default_factory=lambda: _default("ground_storage"))
    omega_at: str = field(default_factory=lambda: _default("omega_at"))
    omega_units: str = field(default_factory=lambda: _default("omega_units"))
    robot_mass: float = 30.0
    robot_leg_length: float = 0.5
    robot_gravity: float = field(default_factory=lambda: _default("gravity"))

    def leg(self, segment_ratio: float, knee_angle: float):
        """The leg at one cell; the leg classes' ValueError names a bad parameter."""
        check.choice("leg kind", self.kind, PLANE_KINDS)
        values: dict[str, Any] = {"leg": self.kind, "stiffness": self.stiffness, "segment_ratio": segment_ratio,
                                  "knee_angle": knee_angle, "damping_ratio": self.damping_ratio,
                                  "normalization": self.normalization, "damping": self.damping}
        return build_leg({**values, **self._kind_settings()})

    def _kind_settings(self) -> dict[str, Any]:
        """The controls only some kinds take (``p1``, ``p2``), for a kind that takes them."""
        return {name: getattr(self, name) for name in ("p1", "p2") if name in leg_class(self.kind).settings}

    def ground(self) -> Ground:
        """The ground the controls describe."""
        return Ground(stiffness_ratio=self.ground_stiffness_ratio, damping_ratio=self.ground_damping_ratio,
                      storage=self.ground_storage)

    def robot(self) -> Robot:
        """The robot in SI: the given mass, leg length and gravity, leg stiffness k = r m g / l0 (eq. 8)."""
        mass = check.positive("robot mass", self.robot_mass)
        length = check.positive("robot leg length", self.robot_leg_length)
        gravity = check.positive("robot gravity", self.robot_gravity)
        return Robot(mass=mass, leg_length=length, leg_stiffness=self.stiffness * mass * gravity / length,
                     gravity=gravity)

    def validate(self) -> None:
        """Raise the library's ValueError for the first bad value: each setting checked by
        its declaration (``segslip.model.options.check``, the CLI's own check, naming the
        setting), then the leg, ground and robot built."""
        check.choice("leg kind", self.kind, PLANE_KINDS)
        for name in VALIDATED:
            if options.SETTINGS[name].group == "leg" and name not in leg_class(self.kind).settings:
                continue
            options.check(name, getattr(self, name))
        self.leg(1.0, 110.0)
        self.ground()
        self.robot()

    def fixed(self) -> dict[str, Any]:
        """The sweep spec's fixed values (flat names) of these controls."""
        values = {"stiffness": self.stiffness, "damping_ratio": self.damping_ratio,
                  "normalization": self.normalization, "damping": self.damping, "speed": self.speed,
                  "height": self.height, "ground_stiffness_ratio": self.ground_stiffness_ratio,
                  "ground_damping_ratio": self.ground_damping_ratio, "ground_storage": self.ground_storage}
        values.update(self._kind_settings())
        return values

    def options(self) -> dict[str, Any]:
        """The sweep spec's options of these controls."""
        return {"omega_at": self.omega_at, "omega_units": self.omega_units}

    def replace(self, **changes) -> "DesignControls":
        """A copy with some values changed (not validated: call ``validate``)."""
        return dataclasses.replace(self, **changes)


@dataclass
class DesignResult:
    """A clicked design: its gait or the reason there is none.

    Attributes
    ----------
    segment_ratio, knee_angle : float
        The cell.
    ok : bool
        True when a periodic gait exists.
    reason : str
        Why not (the status message of ``fixed_point``), empty when ok.
    numbers : dict
        touchdown_angle_deg, eigenvalue, stable, cost_of_locomotion, mobility,
        performance_index, peak loads (``peak_*``, m g / m g l0), stride numbers.
    si : dict
        The same design for the robot of the controls, in SI.
    leg, ground, gait, stride
        The library objects (the stride carries its trajectory).
    """

    segment_ratio: float
    knee_angle: float
    ok: bool
    reason: str
    numbers: dict
    si: dict
    controls: DesignControls
    leg: Any = None
    ground: Any = None
    gait: Any = None
    stride: Any = None

    @property
    def label(self) -> str:
        """Short name of the design: lambda and phi0 to 6 figures (a design recomputed from
        the name is the cell's to 1e-6; 3 figures put phi0 up to 0.008 deg off)."""
        return f"lambda {self.segment_ratio:.6g}, phi0 {self.knee_angle:.6g} deg"


def _finite_or_none(value) -> float | None:
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _pi_of(cost: float | None, omega: float | None, reference: dict | None) -> float | None:
    """eq. 19 for one design against the plane's min(e*) and max(omega) (docs/model.md)."""
    if cost is None or omega is None or not reference:
        return None
    min_cost, max_omega = reference.get("min_cost"), reference.get("max_omega")
    if not min_cost or not max_omega:
        return None
    return reference["w_omega"] * omega / max_omega + reference["w_e"] * cost / min_cost


def _gait_numbers(leg, gait, stride, controls: DesignControls, reference: dict | None) -> dict:
    from ..cost import cost_of, mobility_of, peak_internal_forces

    record = cost_of(gait)
    omega = mobility_of(leg, gait, controls.omega_at, controls.omega_units)
    numbers = {"touchdown_angle_deg": gait.touchdown_angle_deg, "eigenvalue": gait.eigenvalue,
               "stable": bool(gait.stable), "cost_of_locomotion": record.cost_of_locomotion, "mobility": omega,
               "performance_index": _pi_of(record.cost_of_locomotion, omega, reference),
               "apex_height": gait.apex_height, "apex_speed": gait.apex_speed,
               "stride_length": stride.stride_length, "stride_time": stride.stride_time,
               "peak_force": stride.peak_force, "min_leg_length": stride.min_leg_length,
               "leg_loss": record.leg_loss, "ground_loss": record.ground_loss}
    numbers.update(peak_internal_forces(leg, gait) or {})
    return {key: (_finite_or_none(v) if isinstance(v, float) else v) for key, v in numbers.items()}


def _si_numbers(leg, gait, numbers: dict, robot: Robot) -> dict:
    """The design for ``robot`` in SI (docs/model.md "Units")."""
    from ..cost import cost_of

    si = {"mass_kg": robot.mass, "leg_length_m": robot.leg_length, "leg_stiffness_n_per_m": robot.leg_stiffness,
          "relative_stiffness": robot.relative_stiffness}
    if leg.segment_lengths is not None:
        thigh, shank = leg.segment_lengths
        si.update(thigh_m=robot.to_si(thigh, "length"), shank_m=robot.to_si(shank, "length"))
    torque = leg.spring_load == "torque"
    si["knee_spring_constant"] = robot.to_si(leg.spring_constant, "rotational_stiffness" if torque else "stiffness")
    si["knee_spring_unit"] = "N m/rad" if torque else "N/m"
    if gait is None or not gait.ok:
        return si
    si["apex_speed_mps"] = robot.to_si(numbers["apex_speed"], "speed")
    si["apex_height_m"] = robot.to_si(numbers["apex_height"], "length")
    si["peak_leg_force_n"] = robot.to_si(numbers.get("peak_leg_force", numbers["peak_force"]), "force")
    if numbers.get("peak_knee_torque") is not None:
        si["peak_knee_torque_nm"] = robot.to_si(numbers["peak_knee_torque"], "torque")
    si.update((cost_of(gait, robot).si or {}))
    return si


def solve_design(controls: DesignControls, segment_ratio: float, knee_angle: float, *,
                 pi_reference: dict | None = None) -> DesignResult:
    """Solve one design's periodic gait (``segslip.fixed_point``) and what the page shows.

    Parameters
    ----------
    controls : DesignControls
        Everything except the cell.
    segment_ratio, knee_angle : float
        The cell: lambda = thigh/shank and the rest knee angle phi0 [deg].
    pi_reference : dict, optional
        ``min_cost``, ``max_omega``, ``w_e``, ``w_omega`` of the plane, for PI (eq. 19).

    Returns
    -------
    DesignResult
        ``ok`` and the numbers, or ``ok=False`` and the reason (never an exception for a
        numerical failure; a bad control value raises the library's ValueError).

    Examples
    --------
    >>> result = solve_design(DesignControls(damping_ratio=0.1), 1.0, 110.0)
    >>> result.ok, round(result.numbers["touchdown_angle_deg"], 1)
    (True, 27.9)
    """
    from ..gaits import fixed_point
    from ..stride_map import stride

    controls.validate()
    leg = controls.leg(segment_ratio, knee_angle)
    ground = controls.ground()
    robot = controls.robot()
    gait = fixed_point(leg, speed=controls.speed, height=controls.height, ground=ground)
    base = dict(segment_ratio=float(segment_ratio), knee_angle=float(knee_angle), controls=controls, leg=leg,
                ground=ground, gait=gait)
    if not gait.ok:
        return DesignResult(ok=False, reason=gait.reason, numbers={"status": gait.status},
                            si=_si_numbers(leg, None, {}, robot), **base)
    drawn = stride(leg, gait.apex_height, gait.apex_speed, gait.touchdown_angle_deg, ground, trajectory=True)
    if not drawn.ok:  # the fixed point's own stride failed on re-integration: say so
        return DesignResult(ok=False, reason=f"{drawn.status}: {drawn.reason}", numbers={"status": drawn.status},
                            si=_si_numbers(leg, None, {}, robot), **base)
    numbers = _gait_numbers(leg, gait, drawn, controls, pi_reference)
    return DesignResult(ok=True, reason="", numbers=numbers, si=_si_numbers(leg, gait, numbers, robot),
                        stride=drawn, **base)


def _spec_tables(result: DesignResult) -> dict:
    """The sweep spec layout (sections leg, gait, ground, options) of one design."""
    controls = result.controls
    leg = {"kind": controls.kind, "stiffness": controls.stiffness, "segment_ratio": result.segment_ratio,
           "knee_angle": result.knee_angle}
    if "p1" in leg_class(controls.kind).settings:  # the spec's [leg] table names the pair attachment
        leg["attachment"] = [controls.p1, controls.p2]
    leg.update(damping_ratio=controls.damping_ratio, normalization=controls.normalization,
               damping=controls.damping)
    return {"leg": leg, "gait": {"speed": controls.speed, "height": controls.height},
            "ground": {"stiffness_ratio": controls.ground_stiffness_ratio,
                       "damping_ratio": controls.ground_damping_ratio, "storage": controls.ground_storage},
            "options": controls.options()}


def design_toml(result: DesignResult) -> str:
    """The design as a TOML spec fragment (``segslip sweep`` / ``load_spec`` layout, no axes).

    Examples
    --------
    >>> text = design_toml(solve_design(DesignControls(), 1.0, 110.0))
    >>> text.splitlines()[0]
    '# segslip design: lambda 1, phi0 110 deg'
    """
    import tomli_w

    header = f"# segslip design: {result.label}\n"
    if result.ok:
        header += (f"# gait: touchdown angle {result.numbers['touchdown_angle_deg']:.10g} deg, "
                   f"eigenvalue {result.numbers['eigenvalue']:.10g}\n")
    else:
        header += f"# no gait: {result.reason}\n"
    return header + tomli_w.dumps(_spec_tables(result))


def design_json(result: DesignResult) -> str:
    """The design as JSON: the spec tables, the gait numbers (null where undefined), SI values."""
    data = {"design": _spec_tables(result), "ok": result.ok, "reason": result.reason,
            "numbers": result.numbers, "si": result.si}
    return json.dumps(data, indent=2, allow_nan=False, default=str)
