"""Rows A1-A4 of docs/validation.md: the actuated gait (docs/model.md "Actuated gait")
against an energy balance, a model written here from docs/model.md alone and integrated
by scipy, and the limit in which the passive estimate becomes exact."""

import math

import numpy as np
from _page import check_row
from scipy.integrate import solve_ivp

import segslip

LEGS = [segslip.StraightLeg(20.0, damping_ratio=0.1),
        segslip.LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.3, 0.6), damping_ratio=0.1),
        segslip.RotationalKneeLeg(20.0, 1.0, 110.0, damping_ratio=0.1)]
ACTUATORS = ("hip_torque", "leg_thrust", "rest_length")


def test_energy_balance_at_every_actuated_fixed_point():
    """A1: at a periodic gait the apex energy returns, so the actuator's net work is what
    the dampers took and the springs kept at liftoff (each integrated on its own state),
    three legs x three actuators."""
    worst = 0.0
    for leg in LEGS:
        for actuator in ACTUATORS:
            gait = segslip.actuated_gait(leg, speed=1.6, height=1.05, actuator=actuator)
            assert gait.ok, (leg.kind, actuator, gait.reason)
            losses = gait.leg_loss + gait.ground_damping_loss + gait.ground_stored + gait.leg_spring_at_liftoff
            assert gait.total_loss == losses  # its definition
            worst = max(worst, abs(gait.positive_work - gait.negative_work - losses) / losses)
    check_row("A1", worst)


def _straight_law(leg):
    r = leg.stiffness
    return (lambda l: r * (1.0 - l)), (lambda l: 2.0 * 0.1 * math.sqrt(r))


def _linear_knee_law(lam, phi0_deg, p1, p2, r, zeta):
    """docs/model.md "Segmented leg, linear knee spring": l1 = lam l2 with the knee at phi0
    at l = 1; the spring between p1 l1 and p2 l2 from the knee has lk^2 = A + p1 p2 l^2;
    the touchdown stiffness r fixes rk, the reflected damper 2 zeta sqrt(r) fixes bk."""
    phi0 = math.radians(phi0_deg)
    l2 = 1.0 / math.sqrt(lam * lam + 1.0 - 2.0 * lam * math.cos(phi0))
    l1 = lam * l2
    a, b = p1 * l1, p2 * l2
    lk0 = math.sqrt(a * a + b * b - 2.0 * a * b * math.cos(phi0))
    big_a, big_b = a * a + b * b - p1 * p2 * (l1 * l1 + l2 * l2), p1 * p2
    slope1 = big_b / lk0  # dlk/dl at l = 1
    rk = r / slope1**2
    bk = 2.0 * zeta * math.sqrt(r) / slope1**2

    def force(l):
        lk = math.sqrt(big_a + big_b * l * l)
        return rk * (lk0 - lk) * big_b * l / lk

    def damper(l):
        lk = math.sqrt(big_a + big_b * l * l)
        return bk * (big_b * l / lk) ** 2

    return force, damper


def _independent_stride(law, r, height, speed, angle_deg, torque, ground_ratio=100.0, ground_zeta=0.5):
    """Apex to apex with a constant hip torque, the damper and the series ground acting,
    written from docs/model.md alone: (next height, next speed, positive work)."""
    force, damper = law
    rg = ground_ratio * r
    bg = 2.0 * ground_zeta * math.sqrt(rg)
    angle = math.radians(angle_deg)
    fall = math.sqrt(2.0 * (height - math.cos(angle)))
    foot_x = speed * fall + math.sin(angle)

    def parts(state):
        x, y, xd, yd, lg = state[:5]
        big_l = math.hypot(x, y)
        big_l_dot = (x * xd + y * yd) / big_l
        l = big_l + lg
        b_eff = damper(l)
        lg_dot = (force(l) - b_eff * big_l_dot - rg * lg) / (b_eff + bg)
        if lg <= 0.0 and lg_dot < 0.0:
            lg_dot = 0.0
        contact = force(l) - b_eff * (big_l_dot + lg_dot)
        return x, y, big_l, contact, lg_dot

    def rhs(t, state):
        x, y, big_l, contact, lg_dot = parts(state)
        xd, yd = state[2], state[3]
        power = torque * (y * xd - x * yd) / big_l**2
        return [xd, yd, contact * x / big_l + torque * y / big_l**2,
                contact * y / big_l - torque * x / big_l**2 - 1.0, lg_dot, max(power, 0.0)]

    def liftoff(t, state):
        x, y, big_l, contact, _ = parts(state)
        return contact * y / big_l - torque * x / big_l**2  # the vertical ground reaction

    liftoff.terminal, liftoff.direction = True, -1
    start = [-math.sin(angle), math.cos(angle), speed, -fall, 0.0, 0.0]
    # the first instant has a zero reaction only when the torque is zero; start past it
    solution = solve_ivp(rhs, (0.0, 5.0), start, method="DOP853", rtol=1e-12, atol=1e-13, events=liftoff,
                         first_step=1e-6)
    x, y, xd, yd, _, work = solution.y_events[0][0]
    del foot_x
    return y + 0.5 * yd * yd, xd, work


CASES = [(LEGS[0], lambda: _straight_law(LEGS[0])),
         (LEGS[1], lambda: _linear_knee_law(1.0, 110.0, 0.3, 0.6, 20.0, 0.1))]


def test_an_independent_scipy_model_returns_to_the_same_apex():
    """A2: the force law, damper, ground junction and hip torque written here from
    docs/model.md, integrated by scipy's DOP853 at rtol 1e-12 from the reported touchdown
    angle and torque, return to the apex; its positive work is the reported one."""
    miss = work_error = 0.0
    for leg, law in CASES:
        gait = segslip.actuated_gait(leg, speed=1.6, height=1.05, actuator="hip_torque")
        assert gait.ok, gait.reason
        height, speed, work = _independent_stride(law(), 20.0, 1.05, 1.6, gait.touchdown_angle_deg, gait.magnitude)
        miss = max(miss, math.hypot(height - 1.05, speed - 1.6))
        work_error = max(work_error, abs(work / gait.positive_work - 1.0))
    check_row("A2", miss, work_error)


def test_eigenvalues_match_the_independent_model():
    """A3: central differences (step 1e-5) of the scipy model's apex map (h, v) -> (h', v')
    at the gait's touchdown angle and torque: truncation ~1e-10, noise ~1e-8 here and
    ~1e-7 in segslip's own step of 1e-4."""
    worst = 0.0
    for leg, law in CASES:
        gait = segslip.actuated_gait(leg, actuator="hip_torque")
        forces, step = law(), 1e-5
        jac = np.zeros((2, 2))
        for column in range(2):
            delta = np.zeros(2)
            delta[column] = step
            up = _independent_stride(forces, 20.0, 1.05 + delta[0], 1.6 + delta[1], gait.touchdown_angle_deg,
                                     gait.magnitude)
            down = _independent_stride(forces, 20.0, 1.05 - delta[0], 1.6 - delta[1], gait.touchdown_angle_deg,
                                       gait.magnitude)
            jac[:, column] = (np.array(up[:2]) - np.array(down[:2])) / (2.0 * step)
        expected = sorted(np.linalg.eigvals(jac), key=lambda v: (-abs(v), v.imag))
        worst = max(worst, max(abs(got - want) for got, want in zip(gait.eigenvalues, expected)))
        assert gait.stable == (max(abs(v) for v in expected) < 1.0)
    check_row("A3", worst)


def test_the_passive_estimate_becomes_exact_as_the_losses_vanish():
    """A4: the losses are O(zeta) and the actuated gait departs from the passive one by
    O(zeta), so e* / actuated_cost - 1 = O(zeta), down to a floor set by the ground (its
    loss and its O(r/rg) softening of the leg); quoted: relative_error at zeta = 0.0025,
    rg/r = 1000, for hip_torque, leg_thrust, rest_length."""
    ground = segslip.Ground(stiffness_ratio=1000.0, damping_ratio=0.5)
    quoted = []
    for actuator in ACTUATORS:
        errors = [segslip.actuated_gait(segslip.StraightLeg(20.0, damping_ratio=zeta), actuator=actuator,
                                        ground=ground).relative_error for zeta in (0.04, 0.01, 0.0025)]
        assert errors[0] > errors[1] > errors[2] > 0.0
        quoted.append(errors[2])
    check_row("A4", *quoted)
