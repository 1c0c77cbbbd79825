"""One stride from apex to apex: the public call over the compiled core.

``stride(leg, height, speed, touchdown_angle)`` (docs/model.md "Bodies and phases",
"Losses") returns a ``StrideResult`` whose field names are the JSON keys of the CLI.
A numerical failure is a status with a reason, never an exception and never a NaN
reported as a number.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model import validate as check
from .._core import legforce as core
from .._core import stance as st
from ..model import Ground, LinearKneeLeg, RotationalKneeLeg, StraightLeg
from ..model import Status

BACKENDS = ("compiled", "scipy")
_LEG_TYPES = (StraightLeg, LinearKneeLeg, RotationalKneeLeg)
_DENSE_SAMPLES_PER_STEP = 8
_FLIGHT_SAMPLES = 25
_REFERENCE_TOLERANCES = {"rtol": 1e-12, "atol": 1e-12, "loss_atol": 1e-16}  # _scipy_backend's


@dataclass(frozen=True)
class Tolerances:
    """Error control of the compiled integrator.

    ``rtol``/``atol`` govern the hip state (and so the apex map); ``loss_rtol`` and
    ``loss_atol`` the loss integrals and the fast ground state, which need only ~1e-8
    relative accuracy and would otherwise set the step size."""

    rtol: float = 1e-11
    atol: float = 1e-12
    loss_rtol: float = 1e-9
    loss_atol: float = 1e-13

    def __post_init__(self) -> None:
        for name in ("rtol", "atol", "loss_rtol", "loss_atol"):
            check.in_range(name, getattr(self, name), 0.0, 1e-3, high_open=False)

    def to_dict(self) -> dict:
        return {"rtol": self.rtol, "atol": self.atol, "loss_rtol": self.loss_rtol, "loss_atol": self.loss_atol}


DEFAULT_TOLERANCES = Tolerances()


def check_leg(leg: object) -> None:
    if not isinstance(leg, _LEG_TYPES):
        raise ValueError(f"leg must be a StraightLeg, LinearKneeLeg or RotationalKneeLeg, got {leg!r}")


def check_ground(ground: object) -> Ground:
    if ground is None:
        return Ground()
    if not isinstance(ground, Ground):
        raise ValueError(f"ground must be a segslip.Ground or None, got {ground!r}")
    return ground


def check_apex(height: object, speed: object, touchdown_angle: object) -> tuple[float, float, float]:
    """Validated (height, speed, touchdown angle [deg])."""
    return (
        check.positive("height", height),
        check.non_negative("speed", speed),
        check.in_range("touchdown_angle", touchdown_angle, 0.0, 90.0, low_open=False),
    )


def core_parameters(leg, ground: Ground, tolerances: Tolerances, sensitivity: bool = False,
                    losses: bool = True) -> np.ndarray:
    """The packed vector the compiled stride reads (``losses=False``: the apex map only,
    about half the steps; fixed-point iterations use it)."""
    p = leg.packed(ground)
    p[core.P_LOSSES] = 1.0 if losses else 0.0
    p[core.P_RTOL] = tolerances.rtol
    p[core.P_ATOL] = tolerances.atol
    p[core.P_RTOL_LOSS] = tolerances.loss_rtol
    p[core.P_ATOL_LOSS] = tolerances.loss_atol
    p[core.P_SENSITIVITY] = 1.0 if sensitivity else 0.0
    return p


def _number(value: float) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def _state(out: np.ndarray, start: int) -> dict | None:
    values = out[start:start + 4].tolist()
    if not all(map(math.isfinite, values)):
        return None
    return dict(zip(("x", "y", "xd", "yd"), values))



# the keys a stride reports on every surface (CLI table and JSON, fixed points' to_dict)
STRIDE_KEYS = ("status", "reason", "apex_height", "apex_speed", "stance_time", "stride_time", "stride_length",
               "mean_speed", "peak_force", "min_knee_angle_deg", "leg_loss", "ground_loss",
               "cost_of_locomotion")

@dataclass(frozen=True)
class StrideResult:
    """Everything one stride reports. Numbers are None when the stride failed before
    they were defined; ``status`` names the failure and ``reason`` explains it."""

    status: str
    reason: str
    apex_height: float | None
    apex_speed: float | None
    stance_time: float | None
    stride_time: float | None
    stride_length: float | None
    mean_speed: float | None
    peak_force: float | None
    min_knee_angle_deg: float | None
    min_leg_length: float | None
    stance_mobility_integral: float | None
    leg_loss: float | None
    ground_loss: float | None
    ground_damping_loss: float | None
    ground_stored: float | None
    ground_work: float | None
    cost_of_locomotion: float | None
    fall_time: float | None
    rise_time: float | None
    touchdown: dict | None
    liftoff: dict | None
    steps: int
    inputs: dict
    options: dict
    jacobian: list | None = None
    trajectory: dict | None = field(default=None, repr=False)

    @property
    def ok(self) -> bool:
        return self.status == Status.OK.value

    def to_dict(self, trajectory: bool = False) -> dict[str, Any]:
        """The result as JSON-ready data (the trajectory only on request)."""
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "trajectory"}
        if trajectory and self.trajectory is not None:
            out["trajectory"] = {k: np.asarray(v).tolist() for k, v in self.trajectory.items()}
        return out


def public_jacobian(out: np.ndarray, leg) -> list | None:
    """d(next height, next speed)/d(height, speed, angle [rad], stiffness) from the core's
    output (which differentiates by ln(stiffness)); None when it was not computed."""
    matrix = out[st.O_JACOBIAN:st.O_JACOBIAN + 8].reshape(2, 4).copy()
    if not np.all(np.isfinite(matrix)):
        return None
    matrix[:, 3] /= leg.stiffness
    return matrix.tolist()


def result_from_core(out: np.ndarray, leg, ground: Ground, inputs: dict, options: dict,
                     trajectory: dict | None = None) -> StrideResult:
    """Turn the core's output vector into a StrideResult (shared by both backends)."""
    status = Status.from_code(int(out[st.O_STATUS]))
    ok = status is Status.OK
    if ok:
        reason = status.message
    elif status is Status.NO_TOUCHDOWN:
        reason = f"{status.message} (apex {inputs['height']:g} <= cos({inputs['touchdown_angle_deg']:g} deg))"
    else:
        reason = f"{status.message} (at stance time {out[st.O_EVENT_TIME]:.6g})"

    def value(slot: int) -> float | None:
        return _number(out[slot]) if ok else None

    damping_loss = value(st.O_GROUND_DAMPING_LOSS)
    stored = value(st.O_GROUND_STORED)
    ground_loss = None
    cost = None
    if ok:
        ground_loss = damping_loss + (stored if ground.storage == "lost" else 0.0)
        cost = (out[st.O_LEG_LOSS] + ground_loss) / out[st.O_STRIDE_LENGTH]
    min_knee = value(st.O_MIN_KNEE_ANGLE)
    jacobian = public_jacobian(out, leg) if ok and options.get("jacobian") else None
    return StrideResult(
        status=status.value,
        reason=reason,
        apex_height=value(st.O_APEX_HEIGHT),
        apex_speed=value(st.O_APEX_SPEED),
        stance_time=value(st.O_STANCE_TIME),
        stride_time=value(st.O_STRIDE_TIME),
        stride_length=value(st.O_STRIDE_LENGTH),
        mean_speed=value(st.O_MEAN_SPEED),
        peak_force=value(st.O_PEAK_FORCE),
        min_knee_angle_deg=math.degrees(min_knee) if min_knee is not None else None,
        min_leg_length=value(st.O_MIN_LENGTH),
        stance_mobility_integral=value(st.O_MOBILITY_INTEGRAL) if leg.segment_lengths is not None else None,
        leg_loss=value(st.O_LEG_LOSS),
        ground_loss=ground_loss,
        ground_damping_loss=damping_loss,
        ground_stored=stored,
        ground_work=value(st.O_GROUND_WORK),
        cost_of_locomotion=cost,
        fall_time=_number(out[st.O_FALL_TIME]),
        rise_time=value(st.O_RISE_TIME),
        touchdown=_state(out, st.O_TOUCHDOWN),
        liftoff=_state(out, st.O_LIFTOFF),
        steps=int(out[st.O_STEPS]),
        inputs=inputs,
        options=options,
        jacobian=jacobian,
        trajectory=trajectory,
    )


def _trajectory(leg, out: np.ndarray, rows: np.ndarray, height: float, speed: float,
                touchdown_angle: float) -> dict:
    """Samples of the whole stride for plots: falling flight, stance, rising flight."""
    p = leg._p
    fall_time = out[st.O_FALL_TIME]
    foot_x = out[st.O_FOOT_X]
    t_fall = np.linspace(0.0, fall_time, _FLIGHT_SAMPLES, endpoint=False)
    pieces_t = [t_fall]
    pieces_x = [speed * t_fall]
    pieces_y = [height - 0.5 * t_fall**2]
    pieces_l = [np.ones_like(t_fall)]
    pieces_ground = [np.zeros_like(t_fall)]
    stance = np.vstack([np.array([[0.0, -math.sin(touchdown_angle), math.cos(touchdown_angle),
                                   speed, -fall_time, 0.0]]), rows])
    pieces_t.append(fall_time + stance[:, 0])
    pieces_x.append(foot_x + stance[:, 1])
    pieces_y.append(stance[:, 2])
    pieces_l.append(np.hypot(stance[:, 1], stance[:, 2]))
    pieces_ground.append(stance[:, 5])
    if out[st.O_STATUS] == st.OK:
        rise = out[st.O_RISE_TIME]
        t_rise = np.linspace(0.0, rise, _FLIGHT_SAMPLES)[1:]
        x_lo, y_lo, xd_lo, yd_lo = out[st.O_LIFTOFF:st.O_LIFTOFF + 4]
        pieces_t.append(fall_time + out[st.O_STANCE_TIME] + t_rise)
        pieces_x.append(x_lo + xd_lo * t_rise)
        pieces_y.append(y_lo + yd_lo * t_rise - 0.5 * t_rise**2)
        pieces_l.append(np.ones_like(t_rise))
        pieces_ground.append(np.zeros_like(t_rise))
    length = np.concatenate(pieces_l)
    in_stance = np.zeros(length.size, dtype=bool)
    in_stance[t_fall.size:t_fall.size + stance.shape[0]] = True
    force = np.where(in_stance, np.array([core.leg_force(p, float(l)) for l in length]), 0.0)
    torque = np.where(in_stance, np.array([core.knee_torque(p, float(l)) for l in length]), 0.0)
    result = {
        "t": np.concatenate(pieces_t),
        "x": np.concatenate(pieces_x),
        "y": np.concatenate(pieces_y),
        "leg_length": np.minimum(length, 1.0),
        "stance": in_stance,
        "leg_force": force,
        "knee_torque": torque,
        "ground_deflection": np.concatenate(pieces_ground),
        "foot_x": np.full(length.size, foot_x),
    }
    if leg.segment_lengths is not None:
        result["knee_angle_deg"] = np.degrees([core.knee_angle(p, float(l)) for l in result["leg_length"]])
    return result


def stride(leg, height: float, speed: float, touchdown_angle: float, ground: Ground | None = None,
           trajectory: bool = False, *, backend: str = "compiled", jacobian: bool = False,
           tolerances: Tolerances | None = None) -> StrideResult:
    """One stride from an apex state (docs/model.md "Bodies and phases", "Losses").

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
    height, speed : apex height [l0] and forward speed [sqrt(g l0)].
    touchdown_angle : leg angle from the vertical at touchdown [deg], foot ahead, in [0, 90).
    ground : the compliant ground; None means ``Ground()`` (docs/model.md defaults:
        ``rg = 100 r``, ``zeta_g = 0.5``, stored energy lost).
    trajectory : also return samples of t, x, y, leg length, knee angle, force, torque.
    backend : ``"compiled"`` (numba DOP853) or ``"scipy"`` (solve_ivp reference).
    jacobian : (compiled) also return d(next height, next speed)/d(height, speed,
        touchdown angle [rad], stiffness) from the variational equations, as a
        2 x 4 nested list.
    """
    check_leg(leg)
    ground = check_ground(ground)
    height, speed, angle_deg = check_apex(height, speed, touchdown_angle)
    check.choice("backend", backend, BACKENDS)
    tolerances = DEFAULT_TOLERANCES if tolerances is None else tolerances
    if not isinstance(tolerances, Tolerances):
        raise ValueError(f"tolerances must be a segslip.Tolerances, got {tolerances!r}")
    if jacobian and backend != "compiled":
        raise ValueError('jacobian=True needs backend="compiled" (the variational equations)')
    angle = math.radians(angle_deg)
    p = core_parameters(leg, ground, tolerances, sensitivity=jacobian)
    out = np.empty(st.N_OUT)
    rows = None
    if backend == "compiled":
        buffer = np.empty((4096 if trajectory else 0, st.N_TRAJ_COLS))
        count = st.stride_kernel(p, height, speed, angle, out, buffer, _DENSE_SAMPLES_PER_STEP if trajectory else 0)
        rows = buffer[:count]
    else:
        from ._reference import stride_reference

        rows = stride_reference(p, height, speed, angle, out, dense_samples=400 if trajectory else 0,
                                leg=leg)
    options = {
        "leg": leg.to_dict(),
        "ground": ground.to_dict(),
        "backend": backend,
        "tolerances": tolerances.to_dict() if backend == "compiled" else _REFERENCE_TOLERANCES,
        "jacobian": jacobian,
    }
    inputs = {"height": height, "speed": speed, "touchdown_angle_deg": angle_deg}
    samples = None
    if trajectory and out[st.O_STATUS] != st.NO_TOUCHDOWN and rows is not None:
        samples = _trajectory(leg, out, rows, height, speed, angle)
    return result_from_core(out, leg, ground, inputs, options, samples)


def si_stride(robot, height: float, speed: float, touchdown_angle: float, leg=None, ground=None) -> dict:
    """One stride of ``robot`` (a ``segslip.Robot``) from an apex ``height`` [m] and ``speed`` [m/s].

    ``leg`` defaults to a straight leg of this robot's relative stiffness; a leg given
    must have touchdown stiffness equal to it. Returns the dimensionless result and its
    SI counterparts."""
    r = robot.relative_stiffness
    leg = StraightLeg(r) if leg is None else leg
    if not math.isclose(leg.touchdown_stiffness, r, rel_tol=1e-9):
        raise ValueError(f"leg touchdown stiffness {leg.touchdown_stiffness:g} differs from the robot's "
                         f"relative stiffness r = {r:g}")
    result = stride(leg, robot.from_si(height, "length"), robot.from_si(speed, "speed"),
                                  touchdown_angle, ground)
    si = None
    if result.ok:
        energy = result.leg_loss + result.ground_loss
        si = {
            "apex_height_m": robot.to_si(result.apex_height, "length"),
            "apex_speed_mps": robot.to_si(result.apex_speed, "speed"),
            "stance_time_s": robot.to_si(result.stance_time, "time"),
            "stride_time_s": robot.to_si(result.stride_time, "time"),
            "stride_length_m": robot.to_si(result.stride_length, "length"),
            "mean_speed_mps": robot.to_si(result.mean_speed, "speed"),
            "peak_force_n": robot.to_si(result.peak_force, "force"),
            "energy_per_stride_j": robot.to_si(energy, "energy"),
            "mean_power_w": robot.to_si(energy / result.stride_time, "power"),
            "specific_resistance": result.cost_of_locomotion,
        }
    return {"dimensionless": result, "si": si}
