"""Cost of locomotion, mobility, performance index and internal forces
(docs/model.md "Losses and cost of locomotion", "Mobility and performance index"; paper
eqs. 13-19), and the check of the passive approximation (``passive_check``).

A *gait* here is anything carrying the stride fields of ``segslip.StrideResult``
(``leg_loss``, ``ground_loss``, ``stride_length``, ...): a ``StrideResult`` or a fixed
point from ``segslip.gaits``. Every record has ``to_dict()`` whose keys are JSON keys and
states the options that produced it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ..model import validate as check
from .._core import legforce as core
from .._core import stance as st
from ..model import Ground, RotationalKneeLeg
from ..model import Status
from ..model import Robot

OMEGA_AT = ("stance_min", "touchdown", "stance_mean")
OMEGA_UNITS = ("reach", "leg_length")
PI_FORMS = ("signed", "literal")


def _field(gait: Any, name: str):
    """A stride field of a StrideResult or of a fixed point (which may wrap a stride)."""
    if hasattr(gait, name):
        return getattr(gait, name)
    inner = getattr(gait, "stride", None)
    if inner is not None and hasattr(inner, name):
        return getattr(inner, name)
    raise ValueError(f"gait must carry the stride field {name!r} (a StrideResult or a FixedPoint), got {gait!r}")


def _gait_ok(gait: Any) -> bool:
    status = _field(gait, "status")
    return str(status) == Status.OK.value


def _storage_of(gait: Any) -> str | None:
    options = getattr(gait, "options", None) or {}
    ground = options.get("ground") if isinstance(options, dict) else None
    if isinstance(ground, dict):
        return ground.get("storage")
    return None


# --------------------------------------------------------------------------- cost
@dataclass(frozen=True)
class CostRecord:
    """Energy per stride and cost of locomotion of one gait (eqs. 13-17).

    ``leg_loss`` is Em* (eq. 13, the damper on the spring's own coordinate),
    ``ground_damping_loss`` and ``ground_stored`` the two parts of Eg* (eqs. 14-15;
    ``ground_loss`` counts the stored part when the storage option is ``lost``),
    ``total_loss`` E* = Em* + Eg*, ``cost_of_locomotion`` e* = E*/(T* v*) (eq. 17).
    ``si`` (with a ``Robot``) holds the SI values and the specific resistance
    e = P/(m g v) (eq. 16) computed from them."""

    status: str
    leg_loss: float | None
    ground_damping_loss: float | None
    ground_stored: float | None
    ground_loss: float | None
    total_loss: float | None
    stride_length: float | None
    stride_time: float | None
    mean_speed: float | None
    cost_of_locomotion: float | None
    ground_storage: str | None
    si: dict | None = None

    def to_dict(self) -> dict:
        return {name: getattr(self, name) for name in self.__dataclass_fields__}


def cost_of(gait: Any, robot: Robot | None = None) -> CostRecord:
    """The cost record of a gait (docs/model.md "Losses and cost of locomotion").

    A failed gait gives a record with its status and every number None."""
    if robot is not None and not isinstance(robot, Robot):
        raise ValueError(f"robot must be a segslip.Robot or None, got {robot!r}")
    status = str(_field(gait, "status"))
    storage = _storage_of(gait)
    if status != Status.OK.value:
        return CostRecord(status, None, None, None, None, None, None, None, None, None, storage)
    leg_loss = float(_field(gait, "leg_loss"))
    damping = float(_field(gait, "ground_damping_loss"))
    stored = float(_field(gait, "ground_stored"))
    ground_loss = float(_field(gait, "ground_loss"))
    total = leg_loss + ground_loss
    length = float(_field(gait, "stride_length"))
    time = float(_field(gait, "stride_time"))
    speed = length / time
    cost = total / length  # = E* / (T* v*), eq. 17
    si = None
    if robot is not None:
        energy_j = robot.to_si(total, "energy")
        time_s = robot.to_si(time, "time")
        speed_mps = robot.to_si(speed, "speed")
        power_w = energy_j / time_s
        si = {
            "leg_loss_j": robot.to_si(leg_loss, "energy"),
            "ground_loss_j": robot.to_si(ground_loss, "energy"),
            "energy_per_stride_j": energy_j,
            "stride_time_s": time_s,
            "stride_length_m": robot.to_si(length, "length"),
            "mean_speed_mps": speed_mps,
            "mean_power_w": power_w,
            "specific_resistance": power_w / (robot.mass * robot.gravity * speed_mps),  # eq. 16
        }
    return CostRecord(status, leg_loss, damping, stored, ground_loss, total, length, time, speed, cost,
                      storage, si)


# ----------------------------------------------------------------------- mobility
def mobility_of(leg, gait: Any = None, omega_at: str = "stance_min", omega_units: str = "reach") -> float | None:
    """Mobility omega = sqrt(det(J J^T)) = l1 l2 |sin phi| of a gait (eq. 18).

    ``omega_at`` (docs/model.md choice): ``stance_min`` the worst configuration the stance
    passes through (omega is unimodal in l, peaking at phi = 90 deg, so the minimum over
    l in [min leg length, 1] is at an end), ``touchdown`` phi = phi0 (no gait needed),
    ``stance_mean`` the time mean over stance. ``omega_units``: ``reach`` divides by
    (l1 + l2)^2 / 4 (1 is the best a two-link leg can do), ``leg_length`` does not.
    Straight legs, and failed gaits (except at touchdown), give None."""
    check.choice("omega_at", omega_at, OMEGA_AT)
    check.choice("omega_units", omega_units, OMEGA_UNITS)
    if leg.segment_lengths is None:
        return None
    if omega_at == "touchdown":
        return float(leg.mobility(1.0, omega_units))
    if gait is None:
        raise ValueError(f'omega_at={omega_at!r} needs a gait (a StrideResult or FixedPoint); got None')
    if not _gait_ok(gait):
        return None
    if omega_at == "stance_min":
        shortest = float(_field(gait, "min_leg_length"))
        return float(min(leg.mobility(shortest, omega_units), leg.mobility(1.0, omega_units)))
    # the stance integral of l1 l2 |sin phi| rides along in the compiled stance
    mean = float(_field(gait, "stance_mobility_integral")) / float(_field(gait, "stance_time"))
    if omega_units == "reach":
        l1, l2 = leg.segment_lengths
        mean /= (l1 + l2) ** 2 / 4.0
    return float(mean)


# ------------------------------------------------------------ performance index
@dataclass(frozen=True)
class PerformanceIndex:
    """PI = w_omega omega/max(omega) + w_e e*/min(e*) over a set of designs (eq. 19);
    least is best. ``values`` has None where a design had no e* or omega."""

    values: list
    best_index: int | None
    best_value: float | None
    min_cost: float | None
    max_mobility: float | None
    options: dict

    def to_dict(self) -> dict:
        return {"values": self.values, "best_index": self.best_index, "best_value": self.best_value,
                "min_cost": self.min_cost, "max_mobility": self.max_mobility, "options": self.options}


def _as_values(name: str, values: Sequence) -> np.ndarray:
    try:
        array = np.array([np.nan if v is None else float(v) for v in np.ravel(np.asarray(values, dtype=object))])
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a sequence of numbers (None for a missing design), got {values!r}") from None
    return array


def performance_index(e_star_values: Sequence, omega_values: Sequence, w_e: float = 1.0,
                      w_omega: float | None = None, form: str = "signed") -> PerformanceIndex:
    """Performance index over a set of designs (eq. 19, docs/model.md), least is best.

    ``form="signed"`` (default): weights are signed; the default ``w_omega = -1``
    rewards mobility, as the paper's text intends. ``form="literal"``: the paper's
    printed ``+`` form, both weights must be > 0 (``w_omega`` defaults to +1; this
    rewards singular legs). max(omega) and min(e*) are taken over the designs that have
    both numbers; a design missing either (None or NaN) gets None."""
    check.choice("form", form, PI_FORMS)
    w_e = check.real("w_e", w_e)
    if w_omega is None:
        w_omega = -1.0 if form == "signed" else 1.0
    w_omega = check.real("w_omega", w_omega)
    if form == "literal":
        check.positive("w_e (literal form)", w_e)
        check.positive("w_omega (literal form)", w_omega)
    elif w_e == 0.0 and w_omega == 0.0:
        raise ValueError("w_e and w_omega are both 0: the performance index would rank nothing")
    cost = _as_values("e_star_values", e_star_values)
    omega = _as_values("omega_values", omega_values)
    if cost.size != omega.size:
        raise ValueError(f"e_star_values and omega_values must have the same length, got {cost.size} and {omega.size}")
    if np.any(cost[np.isfinite(cost)] <= 0.0):
        raise ValueError("e_star_values must be > 0 (a cost of locomotion), got a value <= 0")
    if np.any(omega[np.isfinite(omega)] < 0.0):
        raise ValueError("omega_values must be >= 0, got a negative value")
    usable = np.isfinite(cost) & np.isfinite(omega)
    options = {"w_e": w_e, "w_omega": w_omega, "form": form, "least_is_best": True,
               "formula": "PI = w_omega*omega/max(omega) + w_e*e*/min(e*)"}
    if not np.any(usable):
        return PerformanceIndex([None] * cost.size, None, None, None, None, options)
    min_cost = float(np.min(cost[usable]))
    max_omega = float(np.max(omega[usable]))
    if max_omega <= 0.0:
        raise ValueError("max(omega) over the designs is 0: omega/max(omega) is undefined")
    index = np.where(usable, w_omega * omega / max_omega + w_e * cost / min_cost, np.nan)
    best = int(np.nanargmin(index))
    values = [float(v) if math.isfinite(v) else None for v in index]
    return PerformanceIndex(values, best, values[best], min_cost, max_omega, options)


# --------------------------------------------------------------- internal forces
def internal_forces(leg, lengths) -> dict:
    """Loads in a massless leg with a point foot at hip-foot distances ``lengths``.

    The leg force F(l) acts along the hip-foot line (no hip or foot torque). For a
    two-link leg the triangle hip-knee-foot has angles alpha1 at the hip (between thigh
    and leg axis) and alpha2 at the foot; a section of the thigh near the hip and of the
    shank near the foot carries F, whose components along the segment are the axial
    forces ``F cos(alpha)`` (compression positive) and across it the shear
    ``F sin(alpha)``; the shank shear times l2 is the knee torque. ``spring_force`` is
    the spring's own load: the straight leg's F, the linear knee spring's compression
    rk (lk0 - lk) [m g], the rotational spring's torque c (phi0 - phi) [m g l0].
    ``knee_joint_force`` is the pin force at the knee: F for the rotational spring and
    the straight leg; for the linear knee spring F plus the spring's push on the shank.
    Returns arrays keyed by name (``leg_length``, ``leg_force``, ``knee_torque``,
    ``thigh_axial``, ``shank_axial``, ``thigh_shear``, ``shank_shear``, ``spring_force``,
    ``knee_joint_force``, ``knee_angle_deg``)."""
    l = np.atleast_1d(np.asarray(lengths, dtype=float))
    p = leg._p
    force = np.array([core.leg_force(p, float(x)) for x in l])
    out: dict[str, np.ndarray] = {"leg_length": l, "leg_force": force}
    if leg.segment_lengths is None:
        zeros = np.zeros_like(l)
        out.update(knee_torque=zeros, thigh_axial=force.copy(), shank_axial=force.copy(), thigh_shear=zeros,
                   shank_shear=zeros.copy(), spring_force=force.copy(), knee_joint_force=np.abs(force),
                   knee_angle_deg=np.full_like(l, np.nan))
        return out
    l1, l2 = leg.segment_lengths
    cos_phi = np.clip((l1**2 + l2**2 - l**2) / (2 * l1 * l2), -1.0, 1.0)
    phi = np.arccos(cos_phi)
    cos_hip = np.clip((l1**2 + l**2 - l2**2) / (2 * l1 * l), -1.0, 1.0)
    cos_foot = np.clip((l2**2 + l**2 - l1**2) / (2 * l2 * l), -1.0, 1.0)
    sin_hip = np.sqrt(1.0 - cos_hip**2)
    sin_foot = np.sqrt(1.0 - cos_foot**2)
    out["knee_angle_deg"] = np.degrees(phi)
    out["knee_torque"] = np.array([core.knee_torque(p, float(x)) for x in l])
    out["thigh_axial"] = force * cos_hip
    out["shank_axial"] = force * cos_foot
    out["thigh_shear"] = force * sin_hip
    out["shank_shear"] = force * sin_foot
    if isinstance(leg, RotationalKneeLeg):
        out["spring_force"] = leg.spring_constant * (leg.rest_knee_angle - phi)
        out["knee_joint_force"] = np.abs(force)
        return out
    # linear knee spring: lk^2 = A + B l^2 (docs/model.md identity)
    a_coef, b_coef, rest = p[core.P_LK_A], p[core.P_LK_B], p[core.P_LK_REST]
    lk = np.sqrt(np.maximum(a_coef + b_coef * l**2, 0.0))
    compression = leg.spring_constant * (rest - lk)
    out["spring_force"] = compression
    # Frame: foot at the origin, hip at (0, l); knee off the axis by alpha2 at the foot.
    knee = np.stack([l2 * sin_foot, l2 * cos_foot])
    hip = np.stack([np.zeros_like(l), l])
    a, c = leg.attachment_lengths
    thigh_dir = (hip - knee) / l1
    shank_dir = -knee / l2
    on_thigh = knee + a * thigh_dir
    on_shank = knee + c * shank_dir
    spring_dir = on_shank - on_thigh
    spring_dir = spring_dir / np.maximum(np.linalg.norm(spring_dir, axis=0), 1e-300)
    # shank equilibrium: ground force F (0, 1) at the foot + spring push + pin force = 0
    pin = -(np.stack([np.zeros_like(l), force]) + compression * spring_dir)
    out["knee_joint_force"] = np.linalg.norm(pin, axis=0)
    return out


PEAK_KEYS = ("leg_force", "knee_torque", "thigh_axial", "shank_axial", "thigh_shear", "shank_shear",
             "spring_force", "knee_joint_force")


def peak_internal_forces(leg, gait: Any, samples: int = 2001) -> dict | None:
    """Peak |load| over a stance: every internal force is a function of the leg length
    alone (massless leg), and the stance sweeps l from 1 down to its minimum and back,
    so the peaks are maxima over l in [min leg length, 1] (grid of ``samples`` points,
    refined by a bounded scalar search). Keys ``peak_<name>``; None for a failed gait."""
    from scipy.optimize import minimize_scalar

    if not _gait_ok(gait):
        return None
    shortest = float(_field(gait, "min_leg_length"))
    grid = np.linspace(shortest, 1.0, int(samples))
    loads = internal_forces(leg, grid)
    peaks = {}
    step = grid[1] - grid[0] if grid.size > 1 else 0.0
    for key in PEAK_KEYS:
        values = np.abs(loads[key])
        i = int(np.argmax(values))
        best = float(values[i])
        if step > 0.0 and 0 < i < grid.size - 1:
            found = minimize_scalar(lambda x: -abs(float(internal_forces(leg, [x])[key][0])),
                                    bounds=(grid[i - 1], grid[i + 1]), method="bounded",
                                    options={"xatol": 1e-12})
            best = max(best, -float(found.fun))
        peaks[f"peak_{key}"] = best
    return peaks


def peak_knee_torque(leg, gait: Any) -> float | None:
    """Peak |knee torque| over the gait's stance [m g l0] (0 for a straight leg)."""
    peaks = peak_internal_forces(leg, gait)
    return None if peaks is None else peaks["peak_knee_torque"]


def gait_extras(leg, gait: Any, omega_at: str = "stance_min", omega_units: str = "reach") -> dict:
    """The keys a fixed point adds to ``fixedpoint --json``: leg_loss, ground_loss,
    ground_stored, cost_of_locomotion, mobility, peak_knee_torque (None where undefined)."""
    record = cost_of(gait)
    return {
        "leg_loss": record.leg_loss,
        "ground_loss": record.ground_loss,
        "ground_stored": record.ground_stored,
        "cost_of_locomotion": record.cost_of_locomotion,
        "mobility": mobility_of(leg, gait, omega_at, omega_units) if record.status == Status.OK.value else None,
        "peak_knee_torque": peak_knee_torque(leg, gait),
    }


# ------------------------------------------------------------------ fixed points
def find_fixed_point(leg, speed: float, height: float, ground: Ground | None = None):
    """The passive fixed point at apex (height, speed), solving the touchdown angle
    (``segslip.gaits.fixed_point``); None when there is none."""
    from ..gaits import fixed_point

    found = fixed_point(leg, speed=speed, height=height, ground=ground)
    return found if _gait_ok(found) else None


# ------------------------------------------------- growth of the loads with phi0
def knee_angle_load_table(kind: str = "linear-knee", stiffness: float = 20.0, segment_ratio: float = 1.0,
                          knee_angles: Sequence[float] = (10, 20, 40, 60, 90, 110, 130, 150, 165, 175),
                          speed: float = 1.6, height: float = 1.05, ground: Ground | None = None,
                          **leg_options) -> list[dict]:
    """Peak internal loads at the passive fixed point (given apex speed and height) for
    rest knee angles phi0 approaching 0 and 180 deg: one row per phi0 with the status
    and ``peak_*`` keys (None where no fixed point exists)."""
    from ..model import make_leg

    rows = []
    for angle in knee_angles:
        leg = make_leg(kind, stiffness=stiffness, segment_ratio=segment_ratio, knee_angle=float(angle),
                       **leg_options)
        gait = find_fixed_point(leg, speed, height, ground)
        row: dict = {"knee_angle": float(angle)}
        if gait is None:
            row["status"] = Status.NO_FIXED_POINT.value
            row.update({f"peak_{k}": None for k in PEAK_KEYS})
        else:
            row["status"] = Status.OK.value
            row.update(peak_internal_forces(leg, gait))
        rows.append(row)
    return rows


# ------------------------------------------------ check of the passive approximation
ACTUATED_RTOL = 1e-10
ACTUATED_ATOL = 1e-12


@dataclass(frozen=True)
class ActuatedStride:
    """One apex-to-apex stride of the lossy, actuated runner (``_core._actuated``).

    Energies per stride: ``actuator_work`` (injected), ``leg_loss`` (leg damper),
    ``ground_damping_loss``, ``ground_stored`` (rg lg^2/2 left at liftoff, lost) and
    ``leg_spring_at_liftoff`` (the massless leg's spring is not at rest when the
    contact force vanishes with a damper; lost in flight). ``energy_change`` is the
    apex energy gain; the balance ``energy_change = actuator_work - losses`` holds."""

    status: str
    reason: str
    apex_height: float | None = None
    apex_speed: float | None = None
    stance_time: float | None = None
    stride_time: float | None = None
    stride_length: float | None = None
    actuator_work: float | None = None
    leg_loss: float | None = None
    ground_damping_loss: float | None = None
    ground_stored: float | None = None
    leg_spring_at_liftoff: float | None = None
    energy_change: float | None = None

    @property
    def ok(self) -> bool:
        return self.status == Status.OK.value

    @property
    def total_loss(self) -> float | None:
        if not self.ok:
            return None
        return self.leg_loss + self.ground_damping_loss + self.ground_stored + self.leg_spring_at_liftoff

    def to_dict(self) -> dict:
        out = {name: getattr(self, name) for name in self.__dataclass_fields__}
        out["total_loss"] = self.total_loss
        return out


def _actuated_parameters(leg, ground: Ground) -> np.ndarray:
    p = leg.packed(ground)
    if not p[core.P_GROUND_DAMPER] > 0.0:
        raise ValueError("ground damping_ratio must be > 0 for the actuated lossy gait (the massless junction "
                         f"needs a ground damper), got {ground.damping_ratio!r}")
    return p


def actuated_stride(leg, height: float, speed: float, touchdown_angle: float, actuator_gain: float,
                    ground: Ground | None = None) -> ActuatedStride:
    """One stride with the leg damper and the ground in the dynamics and an actuator of
    gain ``actuator_gain`` (the spring force is scaled by 1 + gain during
    decompression). Integrated with scipy's Radau (rtol 1e-10) on the compiled RHS."""
    from scipy.integrate import solve_ivp

    from .._core import actuated as ac
    from ..stride_map import check_apex, check_ground, check_leg

    check_leg(leg)
    ground = check_ground(ground)
    height, speed, angle_deg = check_apex(height, speed, touchdown_angle)
    gain = check.non_negative("actuator_gain", actuator_gain)
    p = _actuated_parameters(leg, ground)
    angle = math.radians(angle_deg)
    drop = height - math.cos(angle)
    if not drop > 0.0:
        return ActuatedStride(Status.NO_TOUCHDOWN.value, Status.NO_TOUCHDOWN.message)
    fall_time = math.sqrt(2.0 * drop)
    foot_x = speed * fall_time + math.sin(angle)
    z = np.zeros(ac.N_STATE)
    z[:4] = (-math.sin(angle), math.cos(angle), speed, -fall_time)
    l_min, l_max = p[core.P_L_MIN], p[core.P_L_MAX]
    buffer = np.empty(ac.N_STATE)
    t0 = 0.0
    for phase in (0.0, 1.0):
        def rhs(t, state, phase=phase):
            ac.actuated_rhs(state, p, gain, phase, buffer)
            return buffer.copy()

        def liftoff(t, state, phase=phase):
            return ac.contact_force(state, p, gain, phase)

        def turn(t, state):
            return state[0] * state[2] + state[1] * state[3]

        def hip(t, state):
            return state[1]

        def fold(t, state):
            return ac.leg_length(state) - l_min

        def overextend(t, state):
            return ac.leg_length(state) - l_max

        events = [liftoff, hip, fold, overextend] + ([turn] if phase == 0.0 else [])
        for event, direction in zip(events, (-1, -1, -1, 1, 1)):
            event.terminal = True
            event.direction = direction
        solution = solve_ivp(rhs, (t0, t0 + st.MAX_STANCE_TIME), z, method="Radau", rtol=ACTUATED_RTOL,
                             atol=ACTUATED_ATOL, events=events)
        hits = [i for i in range(len(events)) if solution.t_events[i].size]
        if not hits:
            status = Status.NO_LIFTOFF if solution.status == 0 else Status.STEP_SIZE_UNDERFLOW
            return ActuatedStride(status.value, status.message)
        first = min(hits, key=lambda i: solution.t_events[i][0])
        t0 = float(solution.t_events[first][0])
        z = solution.y_events[first][0].copy()
        if first in (1, 2, 3):
            status = (Status.HIP_HITS_GROUND, Status.LEG_FOLDED, Status.LEG_OVEREXTENDED)[first - 1]
            return ActuatedStride(status.value, f"{status.message} (at stance time {t0:.6g})")
        if first == 0:
            break  # liftoff (possibly before the turn when the gait barely compresses)
    x_lo, y_lo, xd_lo, yd_lo = z[:4]
    if not yd_lo > 0.0:
        return ActuatedStride(Status.LIFTOFF_DESCENDING.value, Status.LIFTOFF_DESCENDING.message)
    if not xd_lo > 0.0:
        return ActuatedStride(Status.BOUNCES_BACKWARD.value, Status.BOUNCES_BACKWARD.message)
    apex_height = y_lo + 0.5 * yd_lo**2
    stride_time = fall_time + t0 + yd_lo
    stride_length = foot_x + x_lo + xd_lo * yd_lo
    lg = z[ac.S_LG]
    stored = 0.5 * p[core.P_GROUND_STIFFNESS] * lg * lg
    spring_left = ac.spring_energy(p, math.hypot(x_lo, y_lo) + lg)
    energy_change = (0.5 * xd_lo**2 + apex_height) - (0.5 * speed**2 + height)
    numbers = (apex_height, xd_lo, t0, stride_time, stride_length, z[ac.S_ACTUATOR_WORK], z[ac.S_LEG_LOSS],
               z[ac.S_GROUND_LOSS], stored, spring_left, energy_change)
    return ActuatedStride(Status.OK.value, Status.OK.message, *map(float, numbers))


@dataclass(frozen=True)
class PassiveCheck:
    """The passive estimate e* against the actuated lossy gait at the same apex
    (height, speed): ``actuated_cost`` = actuator work / stride length of the periodic
    actuated gait, ``relative_error`` = (e* - actuated_cost) / actuated_cost."""

    status: str
    reason: str
    passive_cost: float | None
    actuated_cost: float | None
    relative_error: float | None
    passive_touchdown_angle_deg: float | None
    actuated_touchdown_angle_deg: float | None
    actuator_gain: float | None
    residual: float | None
    actuated: dict | None
    inputs: dict
    options: dict

    def to_dict(self) -> dict:
        return {name: getattr(self, name) for name in self.__dataclass_fields__}


def _touchdown_angle_of(gait) -> float:
    try:
        return float(_field(gait, "touchdown_angle_deg"))
    except ValueError:
        return float(gait.inputs["touchdown_angle_deg"])


def periodic_actuated_gait(leg, speed: float, height: float, ground: Ground | None = None,
                           start: tuple[float, float] | None = None):
    """Touchdown angle [deg] and actuator gain making the actuated lossy stride
    periodic at apex (height, speed) (scipy.optimize.root, hybrid Powell).
    Returns (angle, gain, stride, residual) or None."""
    from scipy.optimize import root

    angle0, gain0 = start

    def residual(unknowns):
        result = actuated_stride(leg, height, speed, unknowns[0], max(unknowns[1], 0.0), ground)
        if not result.ok:
            return np.array([1.0, 1.0])  # pushes the solver back toward completing strides
        return np.array([result.apex_height - height, result.apex_speed - speed])

    solution = root(residual, np.array([angle0, gain0]), method="hybr", options={"xtol": 1e-12})
    angle, gain = float(solution.x[0]), float(max(solution.x[1], 0.0))
    final = actuated_stride(leg, height, speed, angle, gain, ground)
    if not final.ok:
        return None
    miss = float(math.hypot(final.apex_height - height, final.apex_speed - speed))
    return angle, gain, final, miss


def passive_check(leg, speed: float = 1.6, height: float = 1.05, ground: Ground | None = None,
                  passive_gait=None, tolerance: float = 1e-8) -> PassiveCheck:
    """Check the paper's premise (docs/model.md "Losses"): compare e* evaluated on the
    passive fixed point with the actuator work per distance of the real lossy gait
    (damper and ground in the dynamics, ``actuated_stride``) made periodic at the same
    apex by its touchdown angle and actuator gain."""
    from ..stride_map import check_ground

    ground = check_ground(ground)
    speed = check.positive("speed", speed)
    height = check.positive("height", height)
    inputs = {"speed": speed, "height": height}
    options = {"leg": leg.to_dict(), "ground": ground.to_dict(), "actuator": "spring force x (1 + gain) in decompression",
               "integrator": f"scipy Radau rtol={ACTUATED_RTOL:g} atol={ACTUATED_ATOL:g}"}
    _actuated_parameters(leg, ground)  # validates the ground damper
    passive = passive_gait if passive_gait is not None else find_fixed_point(leg, speed, height, ground)
    if passive is None or not _gait_ok(passive):
        return PassiveCheck(Status.NO_FIXED_POINT.value, "no passive fixed point at this apex", None, None, None,
                            None, None, None, None, None, inputs, options)
    record = cost_of(passive)
    passive_angle = _touchdown_angle_of(passive)
    # first guess: the passive losses injected by the actuator over the decompression,
    # where it does u times the spring energy at deepest compression
    from .._core import actuated as ac

    deepest = ac.spring_energy(leg._p, float(_field(passive, "min_leg_length")))
    gain0 = record.total_loss / deepest if deepest > 0 else 0.0
    found = periodic_actuated_gait(leg, speed, height, ground, (passive_angle, gain0))
    if found is None or found[3] > tolerance:
        status = Status.NOT_CONVERGED
        return PassiveCheck(status.value, "the actuated lossy gait did not become periodic"
                            + ("" if found is None else f" (residual {found[3]:.3g})"),
                            record.cost_of_locomotion, None, None, passive_angle, None, None,
                            None if found is None else found[3], None, inputs, options)
    angle, gain, stride_result, miss = found
    actuated_cost = float(stride_result.actuator_work / stride_result.stride_length)
    error = float((record.cost_of_locomotion - actuated_cost) / actuated_cost) if actuated_cost > 0 else None
    return PassiveCheck(Status.OK.value, Status.OK.message, record.cost_of_locomotion, actuated_cost, error,
                        passive_angle, angle, gain, miss, stride_result.to_dict(), inputs, options)


def passive_check_table(kind: str = "straight", stiffness: float = 20.0,
                        damping_ratios: Sequence[float] = (0.02, 0.05, 0.1, 0.2),
                        ground_stiffness_ratios: Sequence[float] = (20.0, 100.0, 1000.0),
                        ground_damping_ratio: float = 0.5, speed: float = 1.6, height: float = 1.05,
                        **leg_options) -> list[dict]:
    """``passive_check`` over damping ratio x ground stiffness ratio: one row each with
    zeta, ground_stiffness_ratio, status, passive_cost, actuated_cost, relative_error."""
    from ..model import make_leg

    rows = []
    for zeta in damping_ratios:
        for ratio in ground_stiffness_ratios:
            leg = make_leg(kind, stiffness=stiffness, damping_ratio=float(zeta), **leg_options)
            ground = Ground(stiffness_ratio=float(ratio), damping_ratio=ground_damping_ratio)
            result = passive_check(leg, speed, height, ground)
            rows.append({"zeta": float(zeta), "ground_stiffness_ratio": float(ratio), "status": result.status,
                         "passive_cost": result.passive_cost, "actuated_cost": result.actuated_cost,
                         "relative_error": result.relative_error,
                         "touchdown_angle_shift_deg": None if result.actuated_touchdown_angle_deg is None
                         else result.actuated_touchdown_angle_deg - result.passive_touchdown_angle_deg})
    return rows
