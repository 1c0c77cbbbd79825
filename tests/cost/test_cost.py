"""Cost of locomotion, mobility and performance index (docs/model.md eqs. 13-19).

Expectations come from an independent scipy solve_ivp of the passive stance with
loss integrands written here, from conservation identities, from closed forms and from
a finite-difference foot Jacobian."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp, trapezoid

import segslip
from segslip import cost

HEIGHT, SPEED, ANGLE = 1.05, 1.6, 27.0


def _legs():
    return [segslip.StraightLeg(20.0, damping_ratio=0.1),
            segslip.LinearKneeLeg(20.0, 0.8, 110.0, attachment=(0.4, 0.7), damping_ratio=0.1),
            segslip.RotationalKneeLeg(20.0, 1.0, 120.0, damping_ratio=0.1)]


def _rate(leg, l):
    """dq/dl of the spring's own coordinate, from the geometry (docs/model.md "Legs")."""
    if isinstance(leg, segslip.StraightLeg):
        return 1.0
    l1, l2 = leg.segment_lengths
    if isinstance(leg, segslip.LinearKneeLeg):
        a, c = leg.attachment_lengths
        phi = math.acos((l1**2 + l2**2 - l**2) / (2 * l1 * l2))
        lk = math.sqrt(a * a + c * c - 2 * a * c * math.cos(phi))
        return a * c * l / (l1 * l2 * lk)  # dlk/dl (docs/model.md)
    cos_phi = (l1**2 + l2**2 - l**2) / (2 * l1 * l2)
    return l / (l1 * l2 * math.sqrt(1 - cos_phi**2))  # dphi/dl


def _independent_losses(leg, ground):
    """Passive stance by solve_ivp (LSODA) with this file's own loss integrands."""
    rg, bg = ground.constants(leg.touchdown_stiffness)
    b = leg.damper_coefficient
    theta = math.radians(ANGLE)
    fall = math.sqrt(2 * (HEIGHT - math.cos(theta)))

    def rhs(t, z):
        x, y, xd, yd, lg = z[:5]
        l = math.hypot(x, y)
        f = leg.force(l)
        l_dot = (x * xd + y * yd) / l
        lg_dot = (f - rg * lg) / bg
        if lg <= 0 and lg_dot < 0:
            lg_dot = 0.0
        return [xd, yd, f * x / l, f * y / l - 1, lg_dot, b * (_rate(leg, l) * l_dot) ** 2, bg * lg_dot**2]

    def liftoff(t, z):
        return math.hypot(z[0], z[1]) - 1.0

    liftoff.terminal, liftoff.direction = True, 1
    z0 = [-math.sin(theta), math.cos(theta), SPEED, -fall, 0, 0, 0]
    sol = solve_ivp(rhs, (1e-12, 5), z0, method="LSODA", rtol=1e-11, atol=1e-13, events=liftoff)
    z = sol.y_events[0][0]
    return z[5], z[6], 0.5 * rg * z[4] ** 2


@pytest.mark.parametrize("leg", _legs(), ids=lambda leg: leg.kind)
def test_losses_match_independent_quadrature(leg):
    ground = segslip.Ground()
    result = segslip.stride(leg, HEIGHT, SPEED, ANGLE, ground)
    assert result.ok
    leg_loss, ground_damping, stored = _independent_losses(leg, ground)
    record = cost.cost_of(result)
    # the core integrates the losses at loss_rtol = 1e-9; LSODA here at 1e-11
    assert record.leg_loss == pytest.approx(leg_loss, rel=1e-6)
    assert record.ground_damping_loss == pytest.approx(ground_damping, rel=1e-6)
    # the stored energy is quadratic in lg(Ts), a fast state: twice the relative error
    assert record.ground_stored == pytest.approx(stored, rel=1e-5)
    assert record.ground_loss == pytest.approx(ground_damping + stored, rel=1e-6)  # storage "lost"
    # eq. 17 from its definition: E* / (T* v*) with v* = stride length / T*
    expected = (leg_loss + ground_damping + stored) / (result.stride_time * result.mean_speed)
    assert record.cost_of_locomotion == pytest.approx(expected, rel=1e-6)


def test_ground_storage_returned_excludes_stored_energy():
    leg = _legs()[0]
    lost = cost.cost_of(segslip.stride(leg, HEIGHT, SPEED, ANGLE, segslip.Ground(storage="lost")))
    kept = cost.cost_of(segslip.stride(leg, HEIGHT, SPEED, ANGLE, segslip.Ground(storage="returned")))
    # the storage option only books the same stored energy differently (same stride)
    assert lost.ground_loss - kept.ground_loss == pytest.approx(lost.ground_stored, rel=1e-12)
    assert kept.ground_storage == "returned"


@pytest.mark.parametrize("leg", _legs(), ids=lambda leg: leg.kind)
def test_ground_energy_balance(leg):
    """Work on the ground, integral of F lg_dot = integral of (rg lg + bg lg_dot) lg_dot
    = stored energy + damping loss (eq. 14 times lg_dot)."""
    result = segslip.stride(leg, HEIGHT, SPEED, ANGLE)
    record = cost.cost_of(result)
    # three separately integrated quantities at loss_rtol = 1e-9
    assert result.ground_work == pytest.approx(record.ground_damping_loss + record.ground_stored, rel=1e-7)


def test_specific_resistance_in_si():
    robot = segslip.Robot(mass=30.0, leg_length=0.6, stiffness=30.0 * 9.81 * 20 / 0.6)
    leg = segslip.StraightLeg(robot.relative_stiffness, damping_ratio=0.1)
    result = segslip.stride(leg, HEIGHT, SPEED, ANGLE)
    record = cost.cost_of(result, robot)
    # by hand: energy unit m g l0, time unit sqrt(l0/g), speed unit sqrt(g l0)
    m, l0, g = 30.0, 0.6, 9.81
    energy = record.total_loss * m * g * l0
    power = energy / (result.stride_time * math.sqrt(l0 / g))
    speed = result.mean_speed * math.sqrt(g * l0)
    assert record.si["mean_power_w"] == pytest.approx(power, rel=1e-12)  # same arithmetic, reordered
    assert record.si["specific_resistance"] == pytest.approx(power / (m * g * speed), rel=1e-12)
    # e = P/(m g v) is dimensionless and equals e* (eq. 16 vs eq. 17)
    assert record.si["specific_resistance"] == pytest.approx(record.cost_of_locomotion, rel=1e-12)


def test_failed_gait_has_no_numbers():
    record = cost.cost_of(segslip.stride(_legs()[0], 0.5, 1.0, 20.0))  # apex below cos(20 deg)
    assert record.status == "no_touchdown"
    assert record.cost_of_locomotion is None and record.total_loss is None


# ---------------------------------------------------------------- mobility
def _foot(l1, l2, hip_angle, knee_angle):
    """Foot position of a two-link leg from (hip angle, internal knee angle)."""
    knee = np.array([l1 * math.sin(hip_angle), -l1 * math.cos(hip_angle)])
    shank = hip_angle + math.pi - knee_angle  # internal angle phi between the segments
    return knee + l2 * np.array([math.sin(shank), -math.cos(shank)])


def _numerical_omega(l1, l2, phi):
    step = 1e-6
    jac = np.column_stack([
        (_foot(l1, l2, 0.3 + step, phi) - _foot(l1, l2, 0.3 - step, phi)) / (2 * step),
        (_foot(l1, l2, 0.3, phi + step) - _foot(l1, l2, 0.3, phi - step)) / (2 * step)])
    return math.sqrt(np.linalg.det(jac @ jac.T))


@pytest.mark.parametrize("ratio,knee", [(1.0, 110.0), (0.6, 70.0), (1.7, 150.0)])
def test_mobility_closed_form_and_jacobian(ratio, knee):
    leg = segslip.RotationalKneeLeg(20.0, ratio, knee)
    l1, l2 = leg.segment_lengths
    phi = math.radians(knee)
    omega = cost.mobility_of(leg, None, omega_at="touchdown", omega_units="leg_length")
    assert omega == pytest.approx(l1 * l2 * abs(math.sin(phi)), rel=1e-12)  # closed form, eq. 18
    # central differences of a smooth map: truncation ~1e-12, rounding ~1e-10
    assert omega == pytest.approx(_numerical_omega(l1, l2, phi), rel=1e-8)
    reach = cost.mobility_of(leg, None, omega_at="touchdown", omega_units="reach")
    assert reach == pytest.approx(omega / ((l1 + l2) ** 2 / 4), rel=1e-12)


def test_reach_mobility_is_one_at_equal_segments_and_right_angle():
    leg = segslip.LinearKneeLeg(20.0, 1.0, 90.0)
    # l1 = l2 and sin 90 deg = 1: omega = l^2 / ((2 l)^2 / 4) = 1 up to rounding
    assert cost.mobility_of(leg, None, "touchdown", "reach") == pytest.approx(1.0, abs=1e-15)


def test_mobility_along_stance_from_trajectory():
    leg = segslip.LinearKneeLeg(20.0, 1.0, 130.0, damping_ratio=0.1)
    result = segslip.stride(leg, HEIGHT, SPEED, ANGLE, trajectory=True)
    tr = result.trajectory
    on = tr["stance"]
    l1, l2 = leg.segment_lengths
    omega = l1 * l2 * np.abs(np.sin(np.radians(tr["knee_angle_deg"][on])))
    lowest = cost.mobility_of(leg, result, "stance_min", "leg_length")
    # the samples pass near, not through, the deepest compression: they stay above the min
    assert lowest <= omega.min() + 1e-12
    assert lowest == pytest.approx(omega.min(), rel=1e-4)  # dense samples, 8 per step
    mean = cost.mobility_of(leg, result, "stance_mean", "leg_length")
    t = tr["t"][on]
    # trapezoid rule over ~100 dense samples of a smooth curve
    assert mean == pytest.approx(trapezoid(omega, t) / (t[-1] - t[0]), rel=1e-4)


def test_straight_leg_has_no_mobility():
    leg = segslip.StraightLeg(20.0)
    assert cost.mobility_of(leg, segslip.stride(leg, HEIGHT, SPEED, ANGLE)) is None


@pytest.mark.parametrize("kwargs", [{"omega_at": "apex"}, {"omega_units": "meters"}])
def test_mobility_bad_options(kwargs):
    with pytest.raises(ValueError, match="omega_"):
        cost.mobility_of(segslip.LinearKneeLeg(20.0, 1.0, 110.0), None, **kwargs)


# ------------------------------------------------------- performance index
def test_performance_index_signed_default():
    e = [0.2, 0.1, 0.4]
    w = [0.5, 0.25, 1.0]
    pi = cost.performance_index(e, w)
    expected = [-0.5 + 2.0, -0.25 + 1.0, -1.0 + 4.0]  # by hand: -w/max(w) + e/min(e)
    assert pi.values == pytest.approx(expected, rel=1e-15)
    assert pi.best_index == 1
    assert pi.options["w_omega"] == -1.0 and pi.options["w_e"] == 1.0 and pi.options["form"] == "signed"


def test_performance_index_literal_and_missing():
    pi = cost.performance_index([0.2, None, 0.1], [0.5, 0.9, 1.0], form="literal")
    assert pi.values[1] is None  # no e*: excluded, and excluded from max(omega)
    # by hand: w/max(w) + e/min(e) over the designs with both numbers
    assert pi.values[0] == pytest.approx(0.5 + 2.0, rel=1e-15)
    assert pi.values[2] == pytest.approx(1.0 + 1.0, rel=1e-15)
    assert pi.best_index == 2
    assert pi.options["w_omega"] == 1.0 and pi.max_mobility == 1.0


@pytest.mark.parametrize("kwargs,match", [
    ({"form": "plus"}, "form"),
    ({"w_e": float("nan")}, "w_e"),
    ({"w_omega": "x"}, "w_omega"),
    ({"w_e": 0.0, "w_omega": 0.0}, "both 0"),
    ({"form": "literal", "w_omega": -1.0}, "w_omega"),
    ({"form": "literal", "w_e": -2.0}, "w_e"),
])
def test_performance_index_bad_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        cost.performance_index([0.1, 0.2], [0.3, 0.4], **kwargs)


@pytest.mark.parametrize("e,w,match", [([0.1], [0.1, 0.2], "same length"), ([0.0, 0.1], [0.1, 0.2], "> 0"),
                                       ([0.1, 0.2], [-0.1, 0.2], ">= 0"), ([0.1, 0.2], [0.0, 0.0], "max")])
def test_performance_index_bad_values(e, w, match):
    with pytest.raises(ValueError, match=match):
        cost.performance_index(e, w)


def _brentq_fixed_point(leg, speed: float, height: float):
    """An independent fixed point: a scan of touchdown angles and brentq on next
    height - height over stride(), keeping a root whose next speed is +speed."""
    from scipy.optimize import brentq

    def residual(angle: float) -> float:
        result = segslip.stride(leg, height, speed, angle)
        return result.apex_height - height if result.ok else math.nan

    angles = np.linspace(1.0, 60.0, 60)
    values = [residual(a) for a in angles]
    for i in range(len(angles) - 1):
        f0, f1 = values[i], values[i + 1]
        if math.isfinite(f0) and math.isfinite(f1) and f0 * f1 <= 0.0 and f0 != f1:
            angle = brentq(residual, angles[i], angles[i + 1], xtol=1e-13, rtol=1e-14)
            result = segslip.stride(leg, height, speed, angle)
            if result.ok and abs(result.apex_speed - speed) < 1e-6 * max(1.0, speed):
                return result
    raise AssertionError("no brentq fixed point")


def test_fixed_point_gait_and_extras():
    """A fixed point from segslip.gaits carries its stride: the cost record and the
    fixedpoint --json extras agree with a brentq fixed point found here on stride()."""
    leg = segslip.LinearKneeLeg(20.0, 1.0, 110.0, damping_ratio=0.1)
    fixed = cost.find_fixed_point(leg, 1.6, 1.05)
    own = _brentq_fixed_point(leg, 1.6, 1.05)
    # both solve next height = height to ~1e-12; e* is smooth in the touchdown angle
    assert cost.cost_of(fixed).cost_of_locomotion == pytest.approx(own.cost_of_locomotion, rel=1e-8)
    extras = cost.gait_extras(leg, fixed)
    assert set(extras) == {"leg_loss", "ground_loss", "ground_stored", "cost_of_locomotion", "mobility",
                           "peak_knee_torque"}
    assert extras["mobility"] == pytest.approx(cost.mobility_of(leg, own), rel=1e-8)  # same gait, two solvers
