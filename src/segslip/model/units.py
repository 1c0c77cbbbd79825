"""SI units <-> the dimensionless model (docs/model.md "Units", paper eqs. 3-10).

Lengths in the free leg length l0, mass in the body mass m, time in s = sqrt(l0/g),
force in m g, energy in m g l0; relative stiffness r = k l0 / (m g); damping
b* = b / m * sqrt(l0 / g).

A robot enters the sweep spec (``[robot]``), the command line (``--mass --leg-length
--leg-stiffness --gravity``) and the API through the settings of
``segslip.model.options`` (``ROBOT_SETTINGS``): ``robot_from_settings`` builds it and
``model_values`` converts a gait given in SI (``speed_mps``, ``height_m``) to the model's
units, once, on input. ``si_companions`` and ``design_in_si`` give results back in SI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

from . import options
from . import validate as check

#: quantity -> (exponent of mass, of length, of gravity) of its unit in SI
_DIMENSIONS = {
    "length": (0, 1, 0),
    "time": (0, 0.5, -0.5),
    "speed": (0, 0.5, 0.5),
    "acceleration": (0, 0, 1),
    "force": (1, 0, 1),
    "energy": (1, 1, 1),
    "power": (1, 0.5, 1.5),
    "stiffness": (1, -1, 1),  # N/m
    "damping": (1, -0.5, 0.5),  # N s/m
    "rotational_stiffness": (1, 1, 1),  # N m/rad
    "rotational_damping": (1, 1.5, 0.5),  # N m s/rad: torque per angular speed
    "torque": (1, 1, 1),
    "specific_resistance": (0, 0, 0),
    "mass": (1, 0, 0),
}
QUANTITIES = tuple(_DIMENSIONS)


#: a robot setting -> the key results record it under (``Robot.si_record``)
_SI_RECORD_KEYS = {"mass": "mass_kg", "leg_length": "leg_length_m", "leg_stiffness": "leg_stiffness_n_per_m",
                   "gravity": "gravity_mps2"}


@dataclass(frozen=True, init=False)
class Robot:
    """A robot in SI: body mass [kg], free leg length [m], leg stiffness [N/m], gravity [m/s^2].

    The keywords are the settings' names (``segslip.model.options``: ``mass``,
    ``leg_length``, ``leg_stiffness``, ``gravity``), as on the command line and in a
    spec's ``[robot]``. ``stiffness`` is kept as an alias of ``leg_stiffness``, as a
    keyword and as an attribute, for code written before the names were one.

    Examples
    --------
    >>> Robot(mass=20.0, leg_length=0.5, leg_stiffness=7848.0).relative_stiffness
    20.0
    >>> Robot(20.0, 0.5, stiffness=7848.0) == Robot(20.0, 0.5, 7848.0)
    True
    """

    mass: float
    leg_length: float
    leg_stiffness: float
    gravity: float = 9.81

    def __init__(self, mass: float, leg_length: float, leg_stiffness: float | None = None, gravity: float = 9.81,
                 *, stiffness: float | None = None) -> None:
        if stiffness is not None:
            if leg_stiffness is not None:
                raise ValueError(f"Robot: give leg_stiffness or its alias stiffness, not both (got leg_stiffness="
                                f"{leg_stiffness!r}, stiffness={stiffness!r})")
            leg_stiffness = stiffness
        if leg_stiffness is None:
            raise ValueError("Robot() needs the leg stiffness: leg_stiffness [N/m] (or its alias stiffness)")
        given = {"mass": mass, "leg_length": leg_length, "leg_stiffness": leg_stiffness, "gravity": gravity}
        for name, value in given.items():
            object.__setattr__(self, name, check.positive(name, value))

    @property
    def stiffness(self) -> float:
        """k [N/m]: the alias of ``leg_stiffness``."""
        return self.leg_stiffness

    def settings(self) -> dict[str, float]:
        """The robot as settings of ``segslip.model.options`` (``ROBOT_SETTINGS``).

        Returns
        -------
        dict
            ``mass``, ``leg_length``, ``leg_stiffness``, ``gravity``.

        Examples
        --------
        >>> Robot(20.0, 0.5, 7848.0).settings()["leg_stiffness"]
        7848.0
        """
        return {"mass": self.mass, "leg_length": self.leg_length, "leg_stiffness": self.leg_stiffness,
                "gravity": self.gravity}

    def si_record(self) -> dict[str, float]:
        """``settings()`` as results record them, under SI keys (``mass_kg``,
        ``leg_length_m``, ``leg_stiffness_n_per_m``, ``gravity_mps2``).

        Examples
        --------
        >>> Robot(20.0, 0.5, 7848.0).si_record()["leg_stiffness_n_per_m"]
        7848.0
        """
        return {_SI_RECORD_KEYS[name]: value for name, value in self.settings().items()}

    @property
    def relative_stiffness(self) -> float:
        """r = k l0 / (m g) (eq. 8)."""
        return self.leg_stiffness * self.leg_length / (self.mass * self.gravity)

    @property
    def time_scale(self) -> float:
        """s = sqrt(l0 / g) [s] (eq. 7)."""
        return math.sqrt(self.leg_length / self.gravity)

    def unit(self, quantity: str) -> float:
        """The SI value of one dimensionless unit of ``quantity``."""
        check.choice("quantity", quantity, QUANTITIES)
        m_exp, l_exp, g_exp = _DIMENSIONS[quantity]
        return self.mass**m_exp * self.leg_length**l_exp * self.gravity**g_exp

    def to_si(self, value, quantity: str):
        """Dimensionless -> SI."""
        return value * self.unit(quantity)

    def from_si(self, value, quantity: str):
        """SI -> dimensionless."""
        return value / self.unit(quantity)

    def damping_ratio_of(self, damping: float) -> float:
        """zeta of a leg damper b [N s/m]: b* = 2 zeta sqrt(r) (eq. 10)."""
        return self.from_si(damping, "damping") / (2.0 * math.sqrt(self.relative_stiffness))


# ------------------------------------------------------------ robot settings in, SI out
#: dimensionless result key -> (its SI companion's key, the quantity of ``Robot.unit``)
SI_COMPANIONS: dict[str, tuple[str, str]] = {
    "apex_height": ("apex_height_m", "length"),
    "apex_speed": ("apex_speed_mps", "speed"),
    "fall_time": ("fall_time_s", "time"),
    "stance_time": ("stance_time_s", "time"),
    "rise_time": ("rise_time_s", "time"),
    "stride_time": ("stride_time_s", "time"),
    "stride_length": ("stride_length_m", "length"),
    "mean_speed": ("mean_speed_mps", "speed"),
    "peak_force": ("peak_force_n", "force"),
    "min_leg_length": ("min_leg_length_m", "length"),
    "thigh_length": ("thigh_length_m", "length"),
    "shank_length": ("shank_length_m", "length"),
    "leg_loss": ("leg_loss_j", "energy"),
    "ground_damping_loss": ("ground_damping_loss_j", "energy"),
    "ground_stored": ("ground_stored_j", "energy"),
    "ground_work": ("ground_work_j", "energy"),
    "ground_loss": ("ground_loss_j", "energy"),
    "peak_knee_torque": ("peak_knee_torque_nm", "torque"),
    "peak_leg_force": ("peak_leg_force_n", "force"),
    "peak_thigh_axial": ("peak_thigh_axial_n", "force"),
    "peak_shank_axial": ("peak_shank_axial_n", "force"),
    "max_step_down": ("max_step_down_m", "length"),
    "max_step_up": ("max_step_up_m", "length"),
    "peak_knee_joint_force": ("peak_knee_joint_force_n", "force"),
}
#: companions derived from two outputs: the energy lost per stride (leg + ground, eq. 17's
#: numerator) [J] and its mean over the stride time [W]
DERIVED_COMPANIONS = {"energy_per_stride_j": "energy", "mean_power_w": "power"}
#: SI unit of each quantity (the companions' ``units`` attribute)
SI_UNITS = {"length": "m", "time": "s", "speed": "m/s", "force": "N", "energy": "J", "power": "W",
            "torque": "N m"}


def si_companions(robot: Robot, values: Mapping[str, Any]) -> dict[str, Any]:
    """The SI companions of dimensionless results (docs/model.md "Units").

    Each key of ``SI_COMPANIONS`` present in ``values`` gets its companion (value times
    ``robot.unit(quantity)``), plus ``energy_per_stride_j`` = (leg_loss + ground_loss)
    m g l0 and ``mean_power_w`` = that energy over the stride time, when the losses (and
    the stride time) are there. Works on floats and on numpy arrays (NaN stays NaN); a
    None value (a failed stride) gives None.

    Parameters
    ----------
    robot : Robot
        The robot.
    values : mapping
        Dimensionless result key -> value (a stride's, a fixed point's or a sweep's outputs).

    Returns
    -------
    dict
        SI key -> value, in ``SI_COMPANIONS`` order, the derived ones last.

    Examples
    --------
    >>> robot = Robot(mass=20.0, leg_length=0.5, leg_stiffness=7848.0)
    >>> si_companions(robot, {"stride_length": 2.0, "peak_force": None})
    {'stride_length_m': 1.0, 'peak_force_n': None}
    """
    def times(value, quantity):
        return None if value is None else value * robot.unit(quantity)

    out = {key: times(values[name], quantity) for name, (key, quantity) in SI_COMPANIONS.items() if name in values}
    if "leg_loss" in values and "ground_loss" in values:
        leg, ground = values["leg_loss"], values["ground_loss"]
        energy = None if leg is None or ground is None else leg + ground
        out["energy_per_stride_j"] = times(energy, "energy")
        if "stride_time" in values:
            period = values["stride_time"]
            out["mean_power_w"] = None if energy is None or period is None else times(energy / period, "power")
    return out


def robot_from_settings(values: Mapping[str, Any], typed: Mapping[str, str] | None = None, *,
                        needs: str = "mass, leg_length and leg_stiffness") -> Robot | None:
    """The robot of settings given by their ``segslip.model.options`` names, or None.

    Parameters
    ----------
    values : mapping
        What the user gave (flat setting names); only ``ROBOT_SETTINGS`` are read, and a
        None value counts as not given.
    typed : mapping, optional
        Setting name -> what the user typed (a flag, a TOML key), named in errors.
    needs : str
        How an error names the three settings a robot needs (e.g. the flags).

    Returns
    -------
    Robot or None
        None when none of mass, leg_length, leg_stiffness (and no gravity) is given.

    Raises
    ------
    ValueError
        A value out of range (naming what was typed), or a robot given in part.

    Examples
    --------
    >>> robot_from_settings({"mass": 20.0, "leg_length": 0.5, "leg_stiffness": 7848.0}).relative_stiffness
    20.0
    >>> robot_from_settings({"mass": 20.0}, {"mass": "--mass"}, needs="the robot's three flags")
    Traceback (most recent call last):
        ...
    ValueError: --mass is given but the robot also needs leg_length, leg_stiffness (give the robot's three flags)
    """
    typed = dict(typed or {})
    given = {name: values[name] for name in options.ROBOT_SETTINGS if values.get(name) is not None}
    if not given:
        return None
    checked = {name: options.check(name, value, typed.get(name)) for name, value in given.items()}
    missing = [name for name in ("mass", "leg_length", "leg_stiffness") if name not in checked]
    if missing:
        first = typed.get(next(iter(checked)), next(iter(checked)))
        raise ValueError(f"{first} is given but the robot also needs {', '.join(missing)} (give {needs})")
    return Robot(checked["mass"], checked["leg_length"], checked["leg_stiffness"],
                 checked.get("gravity", options.SETTINGS["gravity"].default))


def _refuse_both(values: Mapping[str, Any], name: str, si_name: str, typed: Mapping[str, str]) -> None:
    if values.get(name) is not None and values.get(si_name) is not None:
        raise ValueError(f"give either {typed.get(name, name)} or {typed.get(si_name, si_name)}, not both "
                         f"({si_name} is {name} in SI)")


def model_values(values: Mapping[str, Any], robot: Robot | None, typed: Mapping[str, str] | None = None, *,
                 needs: str = "a robot (mass, leg_length and leg_stiffness)") -> dict[str, Any]:
    """Settings in the model's units: a gait given in SI converted (``speed_mps`` to
    ``speed``, ``height_m`` to ``height``, each once: value / ``robot.unit``), and the
    relative stiffness r = k l0/(m g) from the robot (docs/model.md "Units", eq. 8).

    Parameters
    ----------
    values : mapping
        The settings given (flat names; ``ROBOT_SETTINGS`` among them are dropped).
    robot : Robot or None
        The robot (``robot_from_settings``).
    typed : mapping, optional
        Setting name -> what the user typed, named in errors.
    needs : str
        How an error names the robot's settings.

    Returns
    -------
    dict
        The settings without SI names; ``stiffness`` = the robot's r when there is a robot.

    Raises
    ------
    ValueError
        An SI gait without a robot, a gait value given both ways, a ``stiffness`` that
        disagrees with the robot's, or a robot for a rotational knee spring's own constant
        (normalization=knee: N m/rad, not a leg stiffness in N/m).

    Examples
    --------
    >>> robot = Robot(mass=20.0, leg_length=0.5, leg_stiffness=7848.0)
    >>> values = model_values({"speed_mps": 3.5, "height_m": 0.525}, robot)
    >>> round(values["speed"], 4), values["height"], values["stiffness"]
    (1.5803, 1.05, 20.0)
    """
    typed = dict(typed or {})
    out = {name: value for name, value in values.items() if name not in options.ROBOT_SETTINGS}
    for si_name, (name, quantity) in options.SI_GAIT.items():
        _refuse_both(out, name, si_name, typed)
        si_value = out.pop(si_name, None)
        if si_value is None:
            continue
        label = typed.get(si_name, si_name)
        if robot is None:
            raise ValueError(f"{label} is in {options.SETTINGS[si_name].unit} and needs {needs}")
        out[name] = robot.from_si(options.check(si_name, si_value, label), quantity)
    if robot is not None:
        check_robot_stiffness(robot, out, typed)
        out["stiffness"] = robot.relative_stiffness
    return out


def check_robot_stiffness(robot: Robot, values: Mapping[str, Any], typed: Mapping[str, str] | None = None) -> None:
    """Refuse a ``stiffness`` that disagrees with the robot's r = k l0/(m g) (relative
    1e-9: the rounding of a value written out to ten digits), and a robot for a rotational
    knee spring's own constant.

    Parameters
    ----------
    robot : Robot
    values : mapping
        The settings given (``stiffness``, ``leg``, ``normalization`` are read).
    typed : mapping, optional
        Setting name -> what the user typed.

    Raises
    ------
    ValueError
        Naming both keys.
    """
    typed = dict(typed or {})
    stiffness_label, robot_label = typed.get("stiffness", "stiffness"), typed.get("leg_stiffness", "leg_stiffness")
    from .legs import LEGS  # here: the leg classes load numba, which this module does not need

    kind = LEGS.get(values.get("leg"))  # type: ignore[arg-type]
    if kind is not None and kind.spring_load == "torque" and values.get("normalization") == "knee":
        raise ValueError(f"{robot_label} [N/m] cannot give a rotational knee spring's own constant (normalization = "
                         "knee, in N m/rad): use normalization = touchdown with the robot, or give stiffness "
                         "(c in m g l0) without one")
    given = values.get("stiffness")
    if given is None:
        return
    r = robot.relative_stiffness
    given = options.check("stiffness", given, stiffness_label)
    if not math.isclose(given, r, rel_tol=1e-9):
        raise ValueError(f"{stiffness_label} = {given:g} disagrees with the robot's {robot_label}: r = k l0/(m g) = "
                         f"{r:.10g}; give only one of them")


def design_in_si(robot: Robot, leg) -> dict[str, float | None]:
    """A leg's design in SI: segment lengths and spring ends [mm], the spring constant and
    the damper on the spring's own coordinate (docs/model.md "Legs", "Dampers", "Units").

    Parameters
    ----------
    robot : Robot
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg

    Returns
    -------
    dict
        ``thigh_mm``, ``shank_mm`` (knee legs), ``spring_thigh_end_mm``,
        ``spring_shank_end_mm`` (linear knee: distances from the knee), and the spring and
        damper: ``leg_spring_n_per_m`` and ``leg_damper_ns_per_m`` (straight leg),
        ``knee_spring_n_per_m`` and ``knee_damper_ns_per_m`` (linear knee, on the spring's
        length), ``knee_spring_nm_per_rad`` and ``knee_damper_nms_per_rad`` (rotational
        knee, on the knee angle).

    Examples
    --------
    >>> from segslip.model import StraightLeg
    >>> robot = Robot(mass=20.0, leg_length=0.5, leg_stiffness=7848.0)
    >>> round(design_in_si(robot, StraightLeg(20.0))["leg_spring_n_per_m"], 6)
    7848.0
    """
    out: dict[str, float | None] = {}
    millimetres = robot.leg_length * 1000.0
    segments = leg.segment_lengths
    if segments is not None:
        out["thigh_mm"], out["shank_mm"] = segments[0] * millimetres, segments[1] * millimetres
    if hasattr(leg, "attachment_lengths"):
        thigh_end, shank_end = leg.attachment_lengths
        out["spring_thigh_end_mm"], out["spring_shank_end_mm"] = thigh_end * millimetres, shank_end * millimetres
    if leg.spring_load == "torque":
        out["knee_spring_nm_per_rad"] = robot.to_si(leg.spring_constant, "rotational_stiffness")
        out["knee_damper_nms_per_rad"] = robot.to_si(leg.damper_coefficient, "rotational_damping")
    else:
        prefix = "leg" if segments is None else "knee"
        out[f"{prefix}_spring_n_per_m"] = robot.to_si(leg.spring_constant, "stiffness")
        out[f"{prefix}_damper_ns_per_m"] = robot.to_si(leg.damper_coefficient, "damping")
    return out
