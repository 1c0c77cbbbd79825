"""Legs and ground: frozen, self-validating parameter objects (docs/model.md "Legs", "Losses").

Angles in this public API are degrees. ``stiffness`` is the dimensionless relative
stiffness ``r = k l0 / (m g)``; with ``normalization="knee"`` it is the knee spring
constant itself (``rk`` of the linear knee spring, ``c`` of the rotational one). Every
leg packs itself into the float vector the compiled core reads (``packed``).
"""

from __future__ import annotations

import math
import dataclasses
from dataclasses import dataclass
from functools import cached_property
from typing import Any, ClassVar, Mapping

import numpy as np

from . import options
from . import validate as check
from .._core import legforce as core
from .options import DAMPING_RULES, GROUND_STORAGE, LEG_KINDS, NORMALIZATIONS

_DEFAULT = options.defaults()


class _Leg:
    """Behaviour common to every leg; subclasses provide ``_p`` (the packed vector)."""

    kind: ClassVar[str]

    # ---- what a subclass defines ----
    @cached_property
    def _p(self) -> np.ndarray:
        raise NotImplementedError

    # ---- derived constants ----
    @property
    def touchdown_stiffness(self) -> float:
        """-dF/dl at l = 1: the leg's stiffness at touchdown (equals ``stiffness``
        under ``normalization="touchdown"``)."""
        return -float(core.force_and_slope(self._p, 1.0)[1])

    @property
    def spring_constant(self) -> float:
        """Constant of the spring on its own coordinate: r, rk or c."""
        return float(self._p[core.P_SPRING])

    @property
    def damper_coefficient(self) -> float:
        """Damper on the spring's own coordinate: b*, bk* or beta (docs/model.md "damping")."""
        return float(self._p[core.P_DAMPER])

    @property
    def segment_lengths(self) -> tuple[float, float] | None:
        """(thigh l1, shank l2) in units of the free leg length; None for a straight leg."""
        return None

    @property
    def feasible_range(self) -> tuple[float, float]:
        """Leg lengths the mechanism can take: (|l1 - l2|, l1 + l2); (0, inf) straight."""
        return (0.0, math.inf)

    # ---- laws of the leg, scalar or array in l ----
    def _map(self, function, lengths):
        values = np.asarray(lengths, dtype=float)
        out = np.array([function(self._p, float(l)) for l in values.ravel()]).reshape(values.shape)
        return float(out) if out.ndim == 0 else out

    def force(self, length):
        """Leg force F(l) [m g], positive pushing the hip away from the foot."""
        return self._map(core.leg_force, length)

    def stiffness_at(self, length):
        """Leg stiffness -dF/dl at length l."""
        return self._map(lambda p, l: -core.force_and_slope(p, l)[1], length)

    def spring_coordinate(self, length):
        """The spring's own coordinate q(l): l, lk or phi [rad]."""
        return self._map(core.spring_coordinate, length)

    def spring_rate_factor(self, length):
        """dq/dl, so that q_dot = dq/dl * l_dot (the damper acts on q_dot)."""
        return self._map(core.spring_rate_factor, length)

    def knee_angle_at(self, length):
        """Internal knee angle phi(l) [deg]; None for a straight leg."""
        return None

    def knee_torque(self, length):
        """Knee torque [m g l0] (tau dphi = F dl); zero for a straight leg."""
        return self._map(core.knee_torque, length)

    def mobility(self, length, units: str = "reach"):
        """omega = l1 l2 |sin phi| (eq. 18) at length l; None for a straight leg."""
        return None

    def force_length_curve(self, num: int = 200) -> tuple[np.ndarray, np.ndarray]:
        """(l, F(l)) from the shortest feasible length (or 0.3) to the free length 1."""
        low = max(self.feasible_range[0], 0.3)
        lengths = np.linspace(low + 1e-9, 1.0, check.samples("num", num))
        return lengths, np.asarray(self.force(lengths))

    # ---- packing for the compiled core ----
    def packed(self, ground: "Ground | None" = None) -> np.ndarray:
        """The float vector the compiled core reads, with the ground's constants."""
        p = self._p.copy()
        ground = Ground() if ground is None else ground
        rg, bg = ground.constants(self.touchdown_stiffness)
        p[core.P_GROUND_STIFFNESS] = rg
        p[core.P_GROUND_DAMPER] = bg
        return p

    @cached_property
    def _record(self) -> dict:
        record: dict = {"kind": self.kind}
        for item in dataclasses.fields(self):  # type: ignore[arg-type]
            value = getattr(self, item.name)
            record[item.name] = list(value) if isinstance(value, tuple) else value
        return record

    def to_dict(self) -> dict:
        """Every parameter and option of the leg (recorded with every result)."""
        return {key: list(value) if isinstance(value, list) else value for key, value in self._record.items()}


def _damper_for(rule: str, damping_ratio: float, damper: float | None, touchdown_stiffness: float,
                spring_constant: float, rate_at_touchdown: float) -> float:
    """docs/model.md choice ``damping``: the damper on the spring's own coordinate."""
    if rule == "direct":
        return float(damper)  # type: ignore[arg-type]
    if rule == "reflected":
        return 2.0 * damping_ratio * math.sqrt(touchdown_stiffness) / rate_at_touchdown**2
    return 2.0 * damping_ratio * math.sqrt(spring_constant)


def _check_damping(rule: str, damper: float | None) -> None:
    options.check("damping", rule)
    if rule == "direct":
        if damper is None:
            raise ValueError('damper must be given (>= 0) when damping="direct"')
        options.check("damper", damper)
    elif damper is not None:
        raise ValueError(f'damper is only used with damping="direct", got damping={rule!r}')


@dataclass(frozen=True)
class StraightLeg(_Leg):
    """Prismatic spring leg, F = r (1 - l), damper b* = 2 zeta sqrt(r) on l_dot (eq. 1)."""

    stiffness: float = _DEFAULT["stiffness"]
    damping_ratio: float = _DEFAULT["damping_ratio"]
    damping: str = _DEFAULT["damping"]
    damper: float | None = None

    kind: ClassVar[str] = "straight"

    def __post_init__(self) -> None:
        for name in ("stiffness", "damping_ratio"):
            object.__setattr__(self, name, options.check(name, getattr(self, name)))
        _check_damping(self.damping, self.damper)

    @cached_property
    def _p(self) -> np.ndarray:
        p = np.zeros(core.N_PARAMS)
        p[core.P_KIND] = core.STRAIGHT
        p[core.P_SPRING] = self.stiffness
        p[core.P_L_MIN] = -1.0  # never folds: the hip meets the ground first
        p[core.P_L_MAX] = math.inf
        # all damping rules coincide for the straight leg (docs/model.md)
        p[core.P_DAMPER] = _damper_for(self.damping, self.damping_ratio, self.damper,
                                       self.stiffness, self.stiffness, 1.0)
        return p


#: bounds of a working knee linkage, in free leg lengths l0 (docs/model.md "Legs"): a
#: segment shorter than SEGMENT_MIN cannot carry a knee, one longer than SEGMENT_MAX is
#: not a leg, and a knee that lets the leg shorten by less than COMPRESSION_MIN has no
#: stance to speak of. Outside them the core's arithmetic degenerates (division by a
#: vanishing sin phi0, lengths that overflow) long before the physics means anything.
SEGMENT_MIN = 1e-4
SEGMENT_MAX = 1e3
COMPRESSION_MIN = 1e-3


def _segments(segment_ratio: float, knee_angle_rad: float) -> tuple[float, float]:
    """l(phi0) = 1 fixes the shank: l2 = 1/sqrt(lambda^2 + 1 - 2 lambda cos phi0).

    Written as l2 = 1/sqrt((lambda - 1)^2 + 4 lambda sin^2(phi0/2)), which neither
    overflows for large lambda (scaled by max(lambda, 1)) nor cancels near phi0 = 0."""
    scale = max(segment_ratio, 1.0)
    ratio, unit = segment_ratio / scale, 1.0 / scale
    half = math.sin(knee_angle_rad / 2.0)
    root = math.sqrt((ratio - unit) ** 2 + 4.0 * ratio * unit * half * half)
    if root == 0.0:
        return math.inf, math.inf
    shank = unit / root
    return segment_ratio * shank, shank


def _check_linkage(segment_ratio: float, knee_angle: float) -> None:
    """Refuse a knee linkage that cannot work, with the reason (docs/model.md "Legs")."""
    thigh, shank = _segments(segment_ratio, math.radians(knee_angle))
    shown = f"segment_ratio={segment_ratio!r}, knee_angle={knee_angle!r}"
    if min(thigh, shank) < SEGMENT_MIN:
        raise ValueError(f"{shown} gives a segment of {min(thigh, shank):.3g} l0, shorter than {SEGMENT_MIN:g} l0: "
                         "no knee can work (valid segment_ratio roughly [1e-4, 1e4])")
    if max(thigh, shank) > SEGMENT_MAX:
        raise ValueError(f"{shown} gives a segment of {max(thigh, shank):.3g} l0, longer than {SEGMENT_MAX:g} l0: "
                         "the knee is folded too far to be a leg (raise knee_angle)")
    if 1.0 - abs(thigh - shank) < COMPRESSION_MIN:
        raise ValueError(f"{shown} lets the leg shorten by only {1.0 - abs(thigh - shank):.3g} l0 before the knee "
                         f"folds (at least {COMPRESSION_MIN:g} l0 needed): bring segment_ratio nearer 1")


class _KneeMixin:
    """Geometry shared by both knee legs."""

    @property
    def rest_knee_angle(self) -> float:
        """phi0 [rad]."""
        return math.radians(self.knee_angle)  # type: ignore[attr-defined]

    @property
    def segment_lengths(self) -> tuple[float, float]:
        return _segments(self.segment_ratio, self.rest_knee_angle)  # type: ignore[attr-defined]

    @property
    def feasible_range(self) -> tuple[float, float]:
        l1, l2 = self.segment_lengths
        return (abs(l1 - l2), l1 + l2)

    def knee_angle_at(self, length):
        """Internal knee angle phi(l) [deg]."""
        return np.degrees(self._map(core.knee_angle, length))  # type: ignore[attr-defined]

    def mobility(self, length, units: str = "reach"):
        """omega = l1 l2 |sin phi(l)| (eq. 18); ``units="reach"`` divides by (l1+l2)^2/4."""
        check.choice("omega_units", units, ("reach", "leg_length"))
        l1, l2 = self.segment_lengths
        phi = np.radians(self.knee_angle_at(length))
        omega = l1 * l2 * np.abs(np.sin(phi))
        if units == "reach":
            omega = omega / ((l1 + l2) ** 2 / 4.0)
        return float(omega) if np.ndim(omega) == 0 else omega

    def _base_vector(self, kind_code: int) -> np.ndarray:
        l1, l2 = self.segment_lengths
        p = np.zeros(core.N_PARAMS)
        p[core.P_KIND] = kind_code
        p[core.P_THIGH] = l1
        p[core.P_SHANK] = l2
        p[core.P_REST_KNEE] = self.rest_knee_angle
        p[core.P_L_MIN] = abs(l1 - l2)
        p[core.P_L_MAX] = l1 + l2
        return p

    def _validate_knee(self) -> None:
        for name in ("stiffness", "segment_ratio", "knee_angle", "damping_ratio", "normalization"):
            object.__setattr__(self, name, options.check(name, getattr(self, name)))
        _check_damping(self.damping, self.damper)  # type: ignore[attr-defined]
        _check_linkage(self.segment_ratio, self.knee_angle)  # type: ignore[attr-defined]


@dataclass(frozen=True)
class LinearKneeLeg(_KneeMixin, _Leg):
    """Two-segment leg with a linear spring across the knee (eq. 2, the paper's model).

    The spring joins the thigh at ``p1 l1`` and the shank at ``p2 l2`` from the knee
    (``attachment=(p1, p2)``, each in (0, 1]); its length obeys the docs/model.md identity
    ``lk^2 = (p1 - p2)(p1 l1^2 - p2 l2^2) + p1 p2 l^2``."""

    stiffness: float = _DEFAULT["stiffness"]
    segment_ratio: float = _DEFAULT["segment_ratio"]
    knee_angle: float = _DEFAULT["knee_angle"]
    attachment: tuple[float, float] = options.DEFAULT_ATTACHMENT
    damping_ratio: float = _DEFAULT["damping_ratio"]
    normalization: str = _DEFAULT["normalization"]
    damping: str = _DEFAULT["damping"]
    damper: float | None = None

    kind: ClassVar[str] = "linear-knee"

    def __post_init__(self) -> None:
        self._validate_knee()
        try:
            p1, p2 = self.attachment
        except (TypeError, ValueError):
            raise ValueError(f"attachment must be a pair (p1, p2), got {self.attachment!r}") from None
        p1 = options.check("p1", p1, "attachment p1")
        p2 = options.check("p2", p2, "attachment p2")
        object.__setattr__(self, "attachment", (p1, p2))

    @cached_property
    def _p(self) -> np.ndarray:
        l1, l2 = self.segment_lengths
        p1, p2 = self.attachment
        b_coef = p1 * p2
        a_coef = (p1 - p2) * (p1 * l1**2 - p2 * l2**2)
        rest = math.sqrt(a_coef + b_coef)
        rate_at_touchdown = b_coef / rest  # dlk/dl at l = 1
        if self.normalization == "touchdown":
            spring = self.stiffness / rate_at_touchdown**2
        else:
            spring = self.stiffness
        touchdown_stiffness = spring * rate_at_touchdown**2
        p = self._base_vector(core.LINEAR_KNEE)
        p[core.P_SPRING] = spring
        p[core.P_LK_A] = a_coef
        p[core.P_LK_B] = b_coef
        p[core.P_LK_REST] = rest
        p[core.P_DAMPER] = _damper_for(self.damping, self.damping_ratio, self.damper,
                                       touchdown_stiffness, spring, rate_at_touchdown)
        return p

    @property
    def attachment_lengths(self) -> tuple[float, float]:
        """(a, c): distances of the spring's ends from the knee along thigh and shank."""
        l1, l2 = self.segment_lengths
        return self.attachment[0] * l1, self.attachment[1] * l2


@dataclass(frozen=True)
class RotationalKneeLeg(_KneeMixin, _Leg):
    """Two-segment leg with a rotational knee spring, torque c (phi0 - phi)
    (the Rummel-Seyfarth segmented leg, docs/model.md "Legs" 3)."""

    stiffness: float = _DEFAULT["stiffness"]
    segment_ratio: float = _DEFAULT["segment_ratio"]
    knee_angle: float = _DEFAULT["knee_angle"]
    damping_ratio: float = _DEFAULT["damping_ratio"]
    normalization: str = _DEFAULT["normalization"]
    damping: str = _DEFAULT["damping"]
    damper: float | None = None

    kind: ClassVar[str] = "rotational-knee"

    def __post_init__(self) -> None:
        self._validate_knee()

    @cached_property
    def _p(self) -> np.ndarray:
        l1, l2 = self.segment_lengths
        lever = l1 * l2 * math.sin(self.rest_knee_angle)  # 1 / (dphi/dl at l = 1)
        spring = self.stiffness * lever**2 if self.normalization == "touchdown" else self.stiffness
        touchdown_stiffness = spring / lever**2
        p = self._base_vector(core.ROTATIONAL_KNEE)
        p[core.P_SPRING] = spring
        p[core.P_DAMPER] = _damper_for(self.damping, self.damping_ratio, self.damper,
                                       touchdown_stiffness, spring, 1.0 / lever)
        return p


@dataclass(frozen=True)
class Ground:
    """Compliant ground in series with the leg, along the leg (docs/model.md "Losses").

    ``rg = stiffness_ratio * r`` (r the leg's touchdown stiffness),
    ``bg* = 2 damping_ratio sqrt(rg)``; ``storage`` says whether the energy left in the
    ground spring at liftoff is ``lost`` (counted in the ground loss, default) or
    ``returned``."""

    stiffness_ratio: float = _DEFAULT["ground_stiffness_ratio"]
    damping_ratio: float = _DEFAULT["ground_damping_ratio"]
    storage: str = _DEFAULT["ground_storage"]

    def __post_init__(self) -> None:
        object.__setattr__(self, "stiffness_ratio",
                           options.check("ground_stiffness_ratio", self.stiffness_ratio, "ground stiffness_ratio"))
        object.__setattr__(self, "damping_ratio",
                           options.check("ground_damping_ratio", self.damping_ratio, "ground damping_ratio"))
        options.check("ground_storage", self.storage, "ground storage")

    def constants(self, leg_stiffness: float) -> tuple[float, float]:
        """(rg, bg*) for a leg of touchdown stiffness ``leg_stiffness`` (docs/model.md
        "Ground"): rg = stiffness_ratio r, bg* = 2 zeta_g sqrt(rg).

        Raises
        ------
        ValueError
            When rg < 1: the ground would then sink by more than a leg length under
            the body's weight alone, and no stride is meaningful."""
        rg = self.stiffness_ratio * leg_stiffness
        if not rg >= 1.0:
            raise ValueError(f"ground stiffness_ratio {self.stiffness_ratio!r} x leg stiffness {leg_stiffness:.6g} "
                             f"= rg {rg:.3g} < 1: the ground would sink more than a leg length under the body's "
                             "weight (raise the ground stiffness_ratio)")
        return rg, 2.0 * self.damping_ratio * math.sqrt(rg)

    def to_dict(self) -> dict:
        return {"stiffness_ratio": self.stiffness_ratio, "damping_ratio": self.damping_ratio,
                "storage": self.storage}


Leg = StraightLeg | LinearKneeLeg | RotationalKneeLeg


def make_leg(kind: str, **parameters) -> Leg:
    """A leg from its kind name (``straight``, ``linear-knee``, ``rotational-knee``)."""
    check.choice("leg kind", kind, LEG_KINDS)
    cls = {"straight": StraightLeg, "linear-knee": LinearKneeLeg, "rotational-knee": RotationalKneeLeg}[kind]
    try:
        return cls(**parameters)
    except TypeError as error:  # unknown keyword: name it plainly
        raise ValueError(f"{kind} leg: {error}") from None


_LEG_CLASSES = {"straight": StraightLeg, "linear-knee": LinearKneeLeg, "rotational-knee": RotationalKneeLeg}


def build_leg(values: Mapping[str, Any] | None = None, *, typed: Mapping[str, str] | None = None) -> Leg:
    """The leg a flat mapping of settings describes, defaults filled in.

    The one leg builder of the command line, the sweep spec and the studies
    (``segslip.model.options`` declares every name, default and range).

    Parameters
    ----------
    values : mapping, optional
        Setting name -> value: ``leg`` (the kind), ``stiffness``, ``segment_ratio``,
        ``knee_angle``, ``p1``, ``p2``, ``damping_ratio``, ``normalization``,
        ``damping``, ``damper``. Gait and ground names are accepted and ignored. Every
        given value is checked, even one the leg kind does not use.
    typed : mapping, optional
        Setting name -> what the user typed (a CLI flag, a TOML key), named in errors.

    Returns
    -------
    StraightLeg or LinearKneeLeg or RotationalKneeLeg

    Raises
    ------
    ValueError
        An unknown name, or a value outside its range, naming what was typed.

    Examples
    --------
    >>> build_leg().attachment
    (0.3, 0.6)
    >>> build_leg({"leg": "straight", "stiffness": 15.0})
    StraightLeg(stiffness=15.0, damping_ratio=0.1, damping='reflected', damper=None)
    """
    resolved = options.resolve(dict(values or {}), typed)
    kind = resolved["leg"]
    parameters = {name: resolved[name] for name in options.leg_settings(kind) if name not in ("p1", "p2")}
    if kind == "linear-knee":
        parameters["attachment"] = (resolved["p1"], resolved["p2"])
    return _LEG_CLASSES[kind](**parameters)


def build_ground(values: Mapping[str, Any] | None = None, *, typed: Mapping[str, str] | None = None) -> Ground:
    """The ground a flat mapping describes (``ground_stiffness_ratio``,
    ``ground_damping_ratio``, ``ground_storage``), defaults filled in.

    Parameters
    ----------
    values : mapping, optional
        Setting name -> value; other names are checked and ignored.
    typed : mapping, optional
        Setting name -> what the user typed, named in errors.

    Returns
    -------
    Ground

    Examples
    --------
    >>> build_ground({"ground_stiffness_ratio": 30.0}).stiffness_ratio
    30.0
    """
    resolved = options.resolve(dict(values or {}), typed)
    return Ground(stiffness_ratio=resolved["ground_stiffness_ratio"],
                  damping_ratio=resolved["ground_damping_ratio"], storage=resolved["ground_storage"])
