"""Shared fixtures, hypothesis profiles, and an independent model of one stride.

Warnings raised by segslip itself are errors (pyproject filterwarnings).

Hypothesis profiles: ``ci`` (the default, on every machine): derandomised, no example
database, no deadline, a modest number of examples, so the README's test command gives
the same verdict on a newcomer's machine as in CI; ``dev`` (opt in with
``HYPOTHESIS_PROFILE=dev``): random draws, more examples, the example database, for
looking for new failures.

``independent_stride`` re-derives one stride from the model's definitions (docs/model.md
"Bodies and phases", "Legs", "Losses", "Mobility") without any segslip code: its own
force laws and constants from the leg's *input* parameters, scipy's ``solve_ivp`` on its
own right-hand side, the deepest compression as a scipy event at the radial-velocity
zero crossing, the peak force from a fine scan of the trajectory refined by a bounded
scalar search, and every loss as a quadrature of damper power along the trajectory.
"""

from __future__ import annotations

import math
import os
import signal
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import settings

import segslip

# A suite started in the background by a shell without job control (``pytest &`` in a
# script, nohup) inherits SIGINT ignored, and so would every command a signal test starts:
# Ctrl-C could not reach them. Those tests stand for a user at a terminal, so the suite's
# own process takes the default Ctrl-C handler, which its children reset to the default.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

# MuJoCo picks its OpenGL when first imported: without a display, its offscreen EGL, so
# that tests/export/test_pictures.py renders headless (it skips where EGL is missing too)
if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")

settings.register_profile("ci", derandomize=True, database=None, deadline=None, max_examples=30,
                          print_blob=True)
settings.register_profile("dev", deadline=None, max_examples=150, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def total_energy(apex_height: float, apex_speed: float) -> float:
    """Mechanical energy at an apex, E = xd^2/2 + y (docs/model.md "Return map")."""
    return 0.5 * apex_speed**2 + apex_height


@pytest.fixture(params=["straight", "linear-knee", "rotational-knee"])
def any_leg(request):
    """One leg of each kind, at a running gait that completes (r = 20)."""
    if request.param == "straight":
        return segslip.StraightLeg(20.0, damping_ratio=0.1)
    if request.param == "linear-knee":
        return segslip.LinearKneeLeg(20.0, 1.3, 100.0, attachment=(0.3, 0.7), damping_ratio=0.1)
    return segslip.RotationalKneeLeg(20.0, 0.8, 100.0, damping_ratio=0.1)


RUNNING_APEX = {"height": 1.05, "speed": 1.6, "touchdown_angle": 25.0}
DEG = math.pi / 180.0


# ----------------------------------------------------------------- independent model
@dataclass(frozen=True)
class ModelLeg:
    """A leg's constants re-derived from its inputs by docs/model.md's formulas.

    ``rate(l)`` is dq/dl of the spring's own coordinate q (l, lk or phi)."""

    kind: str
    thigh: float
    shank: float
    rest_angle: float  # phi0 [rad]
    attach: tuple  # (a, c) = (p1 l1, p2 l2)
    spring: float  # r, rk or c
    damper: float  # b*, bk* or beta
    touchdown_stiffness: float

    def knee_angle(self, l):
        cos_phi = (self.thigh**2 + self.shank**2 - l * l) / (2.0 * self.thigh * self.shank)
        return math.acos(min(1.0, max(-1.0, cos_phi)))

    def spring_length(self, l):
        a, c = self.attach
        return math.sqrt(a * a + c * c - 2.0 * a * c * math.cos(self.knee_angle(l)))

    def rate(self, l):
        if self.kind == "straight":
            return 1.0
        if self.kind == "linear-knee":
            a, c = self.attach
            return a * c * l / (self.thigh * self.shank * self.spring_length(l))
        return l / (self.thigh * self.shank * math.sin(self.knee_angle(l)))

    def force(self, l):
        if self.kind == "straight":
            return self.spring * (1.0 - l)
        if self.kind == "linear-knee":
            return -self.spring * (self.spring_length(l) - self.spring_length(1.0)) * self.rate(l)
        return self.spring * (self.rest_angle - self.knee_angle(l)) * self.rate(l)


def model_leg(leg) -> ModelLeg:
    """docs/model.md "Legs" and the choices ``stiffness_normalization`` and ``damping``,
    from the leg's input fields only (never its packed core vector)."""
    zeta = leg.damping_ratio
    if leg.kind == "straight":
        damper = leg.damper if leg.damping == "direct" else 2.0 * zeta * math.sqrt(leg.stiffness)
        return ModelLeg("straight", math.nan, math.nan, math.nan, (math.nan, math.nan), leg.stiffness, damper,
                        leg.stiffness)
    ratio, phi0 = leg.segment_ratio, math.radians(leg.knee_angle)
    shank = 1.0 / math.sqrt(ratio**2 + 1.0 - 2.0 * ratio * math.cos(phi0))
    thigh = ratio * shank
    if leg.kind == "linear-knee":
        p1, p2 = leg.attachment
        attach = (p1 * thigh, p2 * shank)
        lk0 = math.sqrt(attach[0] ** 2 + attach[1] ** 2 - 2 * attach[0] * attach[1] * math.cos(phi0))
        rate_td = attach[0] * attach[1] / (thigh * shank * lk0)
    else:
        attach = (math.nan, math.nan)
        rate_td = 1.0 / (thigh * shank * math.sin(phi0))
    # -dF/dl at l = 1 is k (dq/dl)^2 (the spring is at rest there)
    spring = leg.stiffness / rate_td**2 if leg.normalization == "touchdown" else leg.stiffness
    touchdown = spring * rate_td**2
    if leg.damping == "direct":
        damper = leg.damper
    elif leg.damping == "reflected":
        damper = 2.0 * zeta * math.sqrt(touchdown) / rate_td**2
    else:
        damper = 2.0 * zeta * math.sqrt(spring)
    return ModelLeg(leg.kind, thigh, shank, phi0, attach, spring, damper, touchdown)


def model_ground_constants(ground, touchdown_stiffness: float) -> tuple[float, float]:
    """docs/model.md "Losses": rg = ratio r, bg* = 2 zeta_g sqrt(rg)."""
    ground = segslip.Ground() if ground is None else ground
    rg = ground.stiffness_ratio * touchdown_stiffness
    return rg, 2.0 * ground.damping_ratio * math.sqrt(rg)


# scipy at its tightest practical setting: the hip state to ~1e-12
MODEL_RTOL = 1e-12
MODEL_ATOL = 1e-13


def _stance_solution(m: ModelLeg, height: float, speed: float, angle: float):
    from scipy.integrate import solve_ivp

    fall = math.sqrt(2.0 * (height - math.cos(angle)))

    def rhs(t, z):
        x, y, xd, yd = z
        l = math.hypot(x, y)
        f = m.force(l)
        return [xd, yd, f * x / l, f * y / l - 1.0]

    def liftoff(t, z):
        return math.hypot(z[0], z[1]) - 1.0

    def turn(t, z):  # radial velocity l_dot = 0 (times l)
        return z[0] * z[2] + z[1] * z[3]

    liftoff.terminal, liftoff.direction = True, 1.0
    turn.direction = 1.0
    z0 = [-math.sin(angle), math.cos(angle), speed, -fall]
    sol = solve_ivp(rhs, (0.0, 20.0), z0, method="DOP853", rtol=MODEL_RTOL, atol=MODEL_ATOL,
                    events=(liftoff, turn), dense_output=True)
    assert sol.status == 1 and sol.t_events[0].size == 1, "the independent stride did not lift off"
    return sol, fall


def _peak_force(m: ModelLeg, sol, stance_time: float) -> float:
    """Fine scan of F(l(t)) on the dense output, then a bounded search around the best sample."""
    from scipy.optimize import minimize_scalar

    times = np.linspace(0.0, stance_time, 20001)
    states = sol.sol(times)
    forces = [m.force(math.hypot(x, y)) for x, y in zip(states[0], states[1])]
    k = int(np.argmax(forces))
    lo, hi = times[max(k - 1, 0)], times[min(k + 1, times.size - 1)]

    def negative_force(t):
        x, y = sol.sol(t)[:2]
        return -m.force(math.hypot(x, y))

    found = minimize_scalar(negative_force, bounds=(lo, hi), method="bounded", options={"xatol": 1e-12})
    return max(forces[k], -found.fun)


def _quad(function, stance_time: float, events=()) -> float:
    from scipy.integrate import quad

    value, _ = quad(function, 0.0, stance_time, epsabs=0.0, epsrel=1e-11, limit=400, points=events or None)
    return value


def _ground(m: ModelLeg, rg: float, bg: float, sol, stance_time: float):
    """The one-way ground of eqs. 14-15 driven by F(t): (lg(Ts), damping loss, work on it)."""
    from scipy.integrate import solve_ivp

    def rhs(t, z):
        x, y = sol.sol(t)[:2]
        f = m.force(math.hypot(x, y))
        lg_dot = (f - rg * z[0]) / bg
        if z[0] <= 0.0 and lg_dot < 0.0:
            lg_dot = 0.0  # the ground only pushes
        return [lg_dot, bg * lg_dot * lg_dot, f * lg_dot]

    ground = solve_ivp(rhs, (0.0, stance_time), [0.0, 0.0, 0.0], method="DOP853", rtol=1e-12,
                       atol=[1e-16, 1e-18, 1e-18])
    return ground.y[0, -1], ground.y[1, -1], ground.y[2, -1]


def independent_stride(leg, height: float, speed: float, touchdown_angle: float, ground=None) -> dict:
    """One stride of ``leg`` from docs/model.md alone (see the module docstring); keys as
    ``segslip.StrideResult``'s fields."""
    m = model_leg(leg)
    ground = segslip.Ground() if ground is None else ground
    angle = math.radians(touchdown_angle)
    sol, fall = _stance_solution(m, height, speed, angle)
    ts = float(sol.t_events[0][0])
    x_lo, y_lo, xd_lo, yd_lo = sol.y_events[0][0]
    turns = [(t, z) for t, z in zip(sol.t_events[1], sol.y_events[1])]
    t_turn, z_turn = min(turns, key=lambda item: math.hypot(item[1][0], item[1][1]))
    min_length = math.hypot(z_turn[0], z_turn[1])
    foot_x = speed * fall + math.sin(angle)

    def l_and_ldot(t):
        x, y, xd, yd = sol.sol(t)
        l = math.hypot(x, y)
        return l, (x * xd + y * yd) / l

    def damper_power(t):
        l, l_dot = l_and_ldot(t)
        q_dot = m.rate(l) * l_dot
        return m.damper * q_dot * q_dot

    rg, bg = model_ground_constants(ground, m.touchdown_stiffness)
    lg_end, ground_damping, ground_work = _ground(m, rg, bg, sol, ts)
    stored = 0.5 * rg * lg_end**2
    ground_loss = ground_damping + (stored if ground.storage == "lost" else 0.0)
    leg_loss = _quad(damper_power, ts, (t_turn,))
    stride_length = foot_x + x_lo + xd_lo * yd_lo
    stride_time = fall + ts + yd_lo
    result = {
        "apex_height": y_lo + 0.5 * yd_lo**2, "apex_speed": xd_lo, "stance_time": ts, "fall_time": fall,
        "rise_time": yd_lo, "stride_time": stride_time, "stride_length": stride_length,
        "mean_speed": stride_length / stride_time, "min_leg_length": min_length,
        "peak_force": _peak_force(m, sol, ts), "leg_loss": leg_loss, "ground_damping_loss": ground_damping,
        "ground_stored": stored, "ground_work": ground_work, "ground_loss": ground_loss,
        "cost_of_locomotion": (leg_loss + ground_loss) / stride_length, "min_knee_angle_deg": None,
        "stance_mobility_integral": None, "turn_time": t_turn,
    }
    if m.kind != "straight":
        result["min_knee_angle_deg"] = math.degrees(m.knee_angle(min_length))
        result["stance_mobility_integral"] = _quad(
            lambda t: m.thigh * m.shank * math.sin(m.knee_angle(l_and_ldot(t)[0])), ts, (t_turn,))
    return result
